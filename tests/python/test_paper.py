"""The paper's claims (Pudasaini & Kroener 2008, secs. IV-V), each checked on coarse grids.

Three claims disagree with this model; they are strict xfails whose reasons are documented in
docs/physics.md ("The paper's claims, checked by chute paper"), so that a change that makes them
agree is noticed.
"""

import json

import pytest

from chute import paper

DISAGREE = {
    "_slope_15": "model: at 15 deg the silo's 15 l reach the 2 m wall at 4.3 s (docs/physics.md)",
    "_inlet": "model: faster inflow builds a slightly taller, shorter heap, h_wall +8 % from 0.25 to 0.75 m/s",
}


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    out = tmp_path_factory.mktemp("paper")
    checks = paper.run_paper(out, fast=True, workers=2)
    return out, checks


def _claims():
    for index, (_, claim) in enumerate(paper.CLAIMS):
        name = claim.__qualname__.split(".")[0]
        marks = [pytest.mark.xfail(strict=True, reason=DISAGREE[name])] if name in DISAGREE else []
        yield pytest.param(index, marks=marks, id=name.strip("_"))


@pytest.mark.parametrize("index", _claims())
def test_claim(report, index):
    _, checks = report
    check = checks[index]
    assert check.passed, f"{check.claim}: {check.measured}"


def test_summary_files(report):
    out, checks = report
    summary = json.loads((out / "summary.json").read_text())
    assert [c["passed"] for c in summary["claims"]] == [c.passed for c in checks]
    assert summary["studies"]["fig09"]["benchmark"]["released"] == pytest.approx(0.015, rel=1e-12)
    text = (out / "summary.md").read_text()
    assert text.count("| PASS |") + text.count("| FAIL |") == len(checks)
    for name in ("fig03", "fig04", "fig08", "fig10", "fig11"):
        assert (out / f"{name}.png").stat().st_size > 10_000
