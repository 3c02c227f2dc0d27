"""The project's benchmarks (``make bench`` = ``geosmc bench``), outside the runtime packages: ``bench`` (the unicycle
loop every way the project runs it, against a compiled-limit C baseline ``bench_c/unicycle_limit.c``, and the command
line's whole-process ratios) and ``campaign_bench`` (Dask campaign throughput). The geosmc CLI loads this folder from
the source checkout (``geosmc.cli.benchmarks``)."""
