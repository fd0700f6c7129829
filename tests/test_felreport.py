"""The f+E+λ report: readings side by side with Tables 5-10, sampling floors, overlays, the sideways sweep."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from driver.felreport import (PIXEL_SCALES, SIDEWAYS_GRID, append_fel_sections, deviations, odd_share, paper_histograms,
                              readings_section, sampling_floor, sweep_points, tvd, write_sweep_page)
from driver.paperdata import PAPER_DIR, load_table
from driver.papers.fel import assemble_fel, fel_jobs
from driver.store import Store

TABLE = load_table(PAPER_DIR / "dv-solver.json", "")


def test_paper_histograms_are_the_printed_tables():
    h = paper_histograms(TABLE)
    assert sorted(h) == sorted(f"Table{i}" for i in range(5, 11))
    assert sorted(h["Table5"]) == list(range(1, 24, 2)) and h["Table5"][11] == 28.0
    assert sorted(h["Table10"]) == list(range(0, 21)) and h["Table10"][20] == 0.0002


def test_tvd_by_hand():
    paper = {1: 50.0, 3: 50.0}
    assert tvd({"1": 5, "3": 5}, paper) == 0
    assert tvd({"1": 10}, paper) == pytest.approx(0.5)
    assert tvd({"1": 5, "5": 5}, paper) == pytest.approx(0.5)     # a count the paper never saw
    assert tvd({"1": 1, "3": 3}, {1: 25.1, 3: 75.2}) == pytest.approx(0.5 * (abs(0.25 - 25.1 / 100.3)
                                                                              + abs(0.75 - 75.2 / 100.3)))


def test_sampling_floor_is_seeded_and_shrinks_with_n():
    p = paper_histograms(TABLE)["Table5"]
    a, b = sampling_floor(p, 20000), sampling_floor(p, 20000)
    assert a == b and a[0] < a[1]
    big = sampling_floor(p, 500000)
    assert big[0] < a[0] / 2
    # a sample of the paper's own histogram lies within the floor most of the time
    rng = np.random.default_rng(1)
    keys = sorted(p)
    draws = rng.multinomial(20000, np.array([p[k] for k in keys]) / sum(p.values()), size=200)
    inside = [tvd({str(k): int(c) for k, c in zip(keys, d)}, p) <= a[1] for d in draws]
    assert 0.85 <= np.mean(inside) <= 1.0


def test_deviations_name_the_farthest_counts():
    dev = deviations({"1": 900, "3": 100}, {1: 50.0, 3: 50.0}, top=2)
    assert {d[0] for d in dev} == {1, 3}
    by = {d[0]: d for d in dev}
    assert by[1][1] == pytest.approx(90) and by[1][3] > 0 > by[3][3]
    assert odd_share({"1": 1, "2": 3}) == 0.25 and odd_share({}) == 0.0


def test_sweep_grid_and_jobs():
    points = sweep_points()
    assert len(points) >= 24 and len({str(p) for p in points}) == len(points)
    assert set(points[0]) == set(SIDEWAYS_GRID)
    jobs = fel_jobs("quick")
    sweep = [j for j in jobs if isinstance(j.get("scene"), dict) and j["scenario"] == "sideways"]
    pixels = [j for j in jobs if isinstance(j.get("scene"), dict) and j["scenario"] == "noise"]
    assert [j["scene"]["pixels_per_unit"] for j in pixels] == PIXEL_SCALES and 1000.0 in PIXEL_SCALES
    assert len(sweep) == len(points) and {j["scenario"] for j in sweep} == {"sideways"}
    assert len({j["seed"] for j in sweep}) == 1 and all(j["count"] == 5000 for j in sweep)
    readings = {j["scene"] for j in jobs if isinstance(j.get("scene"), str)}
    assert readings == {"random-point", "random-point-from-centre", "random-point-7", "centre"}
    assert jobs[0]["scene"] == "random-point"            # the default reading comes first


def _result(real: dict[str, int], pos: dict[str, int], n: int, name: str = "random-point") -> dict:
    return {"count": n, "real_roots": real, "positive_f": pos, "log10_err_lam": {"-12": n},
            "log10_err_f": {"-13": n}, "failed": 0, "no_close_root": 0, "unstable": 0, "backend": "c",
            "scene_name": name, "scene_model": {"name": name}}


def _synthetic(paper: dict[str, dict[int, float]], specs: list[dict], n: int, seed: int = 0):  # noqa: C901
    """Results drawn from the paper's own histograms for the default reading and the sweep's first
    point, and from a shifted one for the others."""
    rng = np.random.default_rng(seed)

    def draw(table: str, shift: int) -> dict[str, int]:
        keys = sorted(paper[table])
        c = rng.multinomial(n, np.array([paper[table][k] for k in keys]) / sum(paper[table].values()))
        return {str(k + shift): int(v) for k, v in zip(keys, c) if v}
    tables = {"noise-free": ("Table5", "Table6"), "noise": ("Table7", "Table8"), "sideways": ("Table9", "Table10")}
    first_point = next(s for s in specs if isinstance(s.get("scene"), dict))

    def result_of(spec):
        good = spec.get("scene") == "random-point" or spec is first_point
        a, b = tables[spec["scenario"]]
        name = spec["scene"] if isinstance(spec["scene"], str) else "custom"
        return _result(draw(a, 0 if good else 2), draw(b, 0 if good else 1), n, name)
    return result_of


def test_assembled_report_shows_every_reading_the_floor_and_the_sweep(tmp_path):
    specs = [s for s in fel_jobs("quick") if s.get("seed") in (1, 2) or isinstance(s.get("scene"), dict)]
    result_of = _synthetic(paper_histograms(TABLE), specs, 2000)
    computed, seeds = assemble_fel(specs, lambda spec: SimpleNamespace(result=result_of(spec)))
    assert seeds == [1, 2] and computed["default_reading"] == "random-point"
    assert set(computed["readings"]) == {"random-point", "random-point-from-centre", "random-point-7", "centre"}
    assert computed["noise_free"] == computed["readings"]["random-point"]["noise_free"]
    assert computed["noise_free"]["n"] == 4000 and len(computed["sideways_sweep"]) == len(sweep_points())
    page = tmp_path / "dv-solver.md"
    page.write_text("# DV solver\n\n## Provenance\n\n{}\n")
    append_fel_sections(tmp_path, computed, TABLE, {"profile": "test"})
    text = page.read_text()
    assert text.index("## Scene readings side by side") < text.index("## Provenance")
    for i in range(5, 11):
        rows = [line for line in text.splitlines() if line.startswith(f"| Table{i} |") and line.count("|") == 9]
        assert [r.split(" | ")[1] for r in rows] == ["random-point", "random-point-from-centre", "random-point-7",
                                                     "centre"]
        ratios = [float(r.split(" | ")[6]) for r in rows]
        assert ratios[0] < 2.5 and min(ratios[1:]) > 3     # the paper's own draws fit, shifted ones do not
    low = [line for line in text.splitlines() if line.startswith("| Table5 |") and line.count("|") == 7]
    assert len(low) == 4 and low[0].startswith("| Table5 | random-point | 4000 | ")
    for name in ("noise-free", "noise", "sideways"):
        png = tmp_path / f"dv-solver-{name}.png"
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and f"]({png.name})" in text
    assert "### The pixel scale of the noise" in text and "| 1500 | 0.0013 | 2000 |" in text
    assert "(dv-sideways-sweep.md)" in text and (tmp_path / "dv-figure1.png").exists()
    sweep = (tmp_path / "dv-sideways-sweep.md").read_text()
    assert "1 of 72 points fit both tables within the 95% sampling floor" in sweep
    assert "## Sensitivity" in sweep and sweep.count("python3 -m driver job") == len(sweep_points())


def test_sweep_page_says_when_no_point_fits(tmp_path):
    paper = paper_histograms(TABLE)
    pts = [{"params": p, "scene": {"base": "random-point", **p}, "seed": 1, "n": 1000,
            "real_roots_counts": {"11": 1000}, "positive_f_counts": {"6": 700, "7": 300}} for p in sweep_points()[:3]]
    assert write_sweep_page(tmp_path / "s.md", {"sideways_sweep": pts}, TABLE, {})
    text = (tmp_path / "s.md").read_text()
    assert "No point of the 3 comes within the sampling floor" in text and "not a finding about the paper" in text
    assert f"{100 * odd_share(paper['Table10']):.1f}%" in text
    assert not write_sweep_page(tmp_path / "t.md", {}, TABLE, {}) and not (tmp_path / "t.md").exists()
    assert readings_section({}, TABLE, "random-point", []) == ""


def test_report_of_the_fel_sweep_from_a_store(tmp_path):
    """`report --paper dv --sweep solver` from a store: the readings and the sweep come from the stored jobs of
    the current code; a job of the sweep that is missing leaves its point out."""
    from driver.provenance import code_version
    from driver.reproduce import report
    specs = fel_jobs("quick")
    result_of = _synthetic(paper_histograms(TABLE), specs, 1000, seed=4)
    code = code_version("fel")
    missing = [s for s in specs if s["scenario"] == "sideways" and isinstance(s["scene"], dict)][-1]
    with Store(tmp_path / "s.sqlite") as store:
        for spec in (s for s in specs if s is not missing):
            store.record("fel-quick", spec, "done", result=result_of(spec), code=code)
    summary = report("dv", "quick", tmp_path / "out", "test", part="solver", store_path=tmp_path / "s.sqlite",
                     log=lambda *_: None)
    assert summary["dv-solver"]["—"] == 0
    sweep = (tmp_path / "out" / "dv-sideways-sweep.md").read_text()
    assert sweep.count("python3 -m driver job") == len(sweep_points()) - 1


def test_insert_section_goes_before_the_provenance(tmp_path):
    from driver.report import insert_section
    page = tmp_path / "p.md"
    page.write_text("# T\n\n## Provenance\n\n{}\n")
    insert_section(page, "## Extra\n")
    assert page.read_text() == "# T\n\n## Extra\n\n## Provenance\n\n{}\n"
    bare = tmp_path / "q.md"
    bare.write_text("# T\n")
    insert_section(bare, "## Extra\n")          # a page without provenance gets it at the end
    assert bare.read_text() == "# T\n## Extra\n"
