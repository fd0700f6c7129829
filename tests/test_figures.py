"""Figures 1 and 2 from aggregated f+E+λ results (driver/figures.py)."""

from __future__ import annotations

from driver.figures import append_figures, write_figures


def test_figures_written_and_linked(tmp_path):
    data = {"noise_free": {"n": 10, "log10_err_lam_counts": {"-12": 6, "-11.5": 3, "99": 1},
                           "log10_err_f_counts": {"-13": 9, "99": 1},
                           "real_roots_counts": {"9": 4, "11": 6}, "positive_f_counts": {"5": 7, "6": 3}}}
    paths = write_figures(data, tmp_path)
    assert [p.name for p in paths] == ["dv-figure1.png", "dv-figure2.png"]
    assert all(p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and p.stat().st_size > 1000 for p in paths)
    md = tmp_path / "dv-solver.md"
    md.write_text("# Tables\n")
    append_figures(md, paths)
    text = md.read_text()
    assert "![dv-figure1](dv-figure1.png)" in text and "![dv-figure2](dv-figure2.png)" in text


def test_no_noise_free_data_no_figures(tmp_path):
    assert write_figures({"noise": {"n": 1}}, tmp_path) == []
    assert list(tmp_path.iterdir()) == []


def test_stability_section(tmp_path):
    from driver.felreport import append_stability, median_bin
    assert median_bin({"-12": 6, "-11.5": 3, "99": 1}) == "[-12, -11.5)"
    assert median_bin({"-12": 1, "99": 3}) == "no root"
    md = tmp_path / "dv-solver.md"
    md.write_text("# Tables\n\n## Provenance\n\nx\n")
    append_stability(md, {"noise_free": {"n": 10, "failed": 1, "unstable": 2, "no_close_root": 1,
                                         "log10_err_lam_counts": {"-12": 6, "-11.5": 3, "99": 1},
                                         "log10_err_f_counts": {"-13": 9, "99": 1}}})
    text = md.read_text()
    assert "| noise-free | 10 | 1 | 2 | 1 (10.000%) | [-12, -11.5) | [-13, -12.5) |" in text
    assert text.index("## Stability") < text.index("## Provenance")
