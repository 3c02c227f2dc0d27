"""Helpers for the command-line tests (imported as `clitools`: tests/ is on sys.path through tests/conftest.py)."""
from geosmc import cli


def run(capsys, *argv):
    """``geosmc ARGV…`` in this process: (exit code, stdout, stderr)."""
    rc = cli.main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return rc, out, err


def one_line_error(rc, err, *fragments):
    """Exit code 2 and one line ``geosmc: error: …`` on stderr naming every fragment."""
    assert rc == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("geosmc: error: "), err
    for f in fragments:
        assert f in lines[0], lines[0]
