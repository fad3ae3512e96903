"""eostab.paper(): the reproduction from Python, its default scenario folder found from the module's file."""

import json
from pathlib import Path

import pytest

import eostab
from conftest import INSTALLED, SCENARIOS, run_cli

# The folder paper() finds by default: the source tree's scenarios from the build tree (its
# locator), the copy inside the package when pip installed it (eostab/data/scenarios).
DEFAULT = Path(eostab.__file__).parent / "data" / "scenarios" if INSTALLED else SCENARIOS


@pytest.fixture(scope="module")
def cli_paper(tmp_path_factory):
    out = tmp_path_factory.mktemp("cli-paper") / "paper"
    run_cli("paper", "--out", out, "--jobs", "2", "--scenarios", DEFAULT)
    return out


def test_the_default_folder_is_the_source_trees_scenarios_and_the_claims_equal_the_clis(cli_paper, tmp_path):
    by_default = eostab.paper(jobs=2, out=tmp_path / "p")
    explicit = eostab.paper(DEFAULT, jobs=2)
    assert by_default["total"] == explicit["total"] > 0
    assert by_default["held"] == explicit["held"]
    assert [r["ours"] for r in by_default["claims"]] == [r["ours"] for r in explicit["claims"]]
    assert by_default["out_dir"] == str(tmp_path / "p") and explicit["out_dir"] is None
    # The same metrics document as `eostab paper` (bit for bit: one engine).
    cli = json.loads((cli_paper / "metrics.json").read_text())
    ours = json.loads((tmp_path / "p" / "metrics.json").read_text())
    assert ours == cli
    assert "| claim" in by_default["report_markdown"] or by_default["report_markdown"].count("|") > 10


def test_a_folder_without_the_claims_is_a_located_error(tmp_path):
    with pytest.raises(eostab.ScenarioError, match="paper.toml"):
        eostab.paper(tmp_path, jobs=1)
