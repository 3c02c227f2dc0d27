"""The help says what the code does (issue 20): one default per option, none for flags, the batch-size default of
the engine, and every command in the command synopsis of docs/cli.md."""
import argparse
import re
from pathlib import Path

from geosmc import cli
from geosmc.campaign.engine import DEFAULT_MAX_BATCH


def _subparsers():
    ap = cli.build_parser()
    sub = next(a for a in ap._actions if isinstance(a, argparse._SubParsersAction))
    return sub.choices


def test_no_flag_shows_a_default_and_no_option_two():
    for name, p in _subparsers().items():
        text = " ".join(p.format_help().split())
        assert "(default: True)" not in text and "(default: False)" not in text, name
        for a in p._actions:
            h = p._get_formatter()._get_help_string(a) or ""
            assert h.replace("%(default)s", "").lower().count("default") <= 1, (name, a.dest, h)


def test_campaign_batch_size_default_is_the_engines():
    text = " ".join(_subparsers()["campaign"].format_help().split())
    assert f"min({DEFAULT_MAX_BATCH}, ceil(N / (4 W)))" in text


def test_docs_synopsis_names_every_command():
    page = (Path(__file__).resolve().parents[2] / "docs" / "cli.md").read_text()
    synopsis = page.split("# Command line", 1)[1].split("```", 2)[1]
    for name in _subparsers():
        assert re.search(rf"^geosmc {re.escape(name)}\b|\| geosmc {re.escape(name)}\b", synopsis, re.M), name
