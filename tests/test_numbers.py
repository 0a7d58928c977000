"""The README's and docs/results.md's numbers are read back from the files they name, and no page states a difference
not shown as equality.

Each expected row or phrase is computed here from the committed results (medians with numpy, flat
counts from the singular values, the claims from `mjx_space.stats`, timings from the sweeps'
`/usr/bin/time -v` logs, the reference's numbers from `mjx_space/reference.json`), so a page fails
as soon as its numbers drift from its files.
"""

import json
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from mjx_space.config import MODES
from mjx_space.stats import claim_label, claim_tests

ROOT = Path(__file__).parents[1]
README = (ROOT / "README.md").read_text()
REFERENCE_PAGE = (ROOT / "docs" / "reference.md").read_text()  # the defaults table
PAPER = json.loads((ROOT / "results" / "paper" / "results.json").read_text())
REFERENCE = json.loads((ROOT / "mjx_space" / "reference.json").read_text())
PAGES = [ROOT / "README.md", *sorted((ROOT / "docs").rglob("*.md"))]

# How pages once stated a difference that was not shown as if there were none; none of them may come back.
AS_EQUALITY = (
    "no effect",
    "change no ",
    "changes nothing",
    "change nothing",
    "nothing significant",
    "no excess",
    "not > ",
    "no difference",
    "nothing measurable",
    "nothing else moves",
    ": none (`",
    "| none",
    "is unchanged (",
    "no measure moves",
    "no change of any measure",
)


def fmt_p(p: float) -> str:
    """p as the README writes it: 9.3e-10, 1.0e-4 below 0.001, else two significant digits."""
    if p < 1e-3:
        mantissa, exponent = f"{p:.1e}".split("e")
        return f"{mantissa}e{int(exponent)}"
    return f"{p:.2g}"


def by_mode(runs: list[dict], key: str) -> dict[str, np.ndarray]:
    return {m: np.array([r[key] for r in runs if r["mode"] == m]) for m in MODES}


def flat_count(runs: list[dict], mode: str) -> int:
    sv = np.array([r["sv_h"] for r in runs if r["mode"] == mode])
    return int(np.sum(sv[:, 2] < 0.1 * sv[:, 1]))


def wall_and_peak(log: Path) -> tuple[str, float]:
    """'1 h 40 min' and the peak RSS in GB from a `/usr/bin/time -v` log."""
    text = log.read_text()
    h, m, s = (
        int(float(x))
        for x in re.search(r"Elapsed \(wall clock\) time \(h:mm:ss or m:ss\): (\S+)", text).group(1).split(":")
    )
    minutes = round(h * 60 + m + s / 60)
    kb = int(re.search(r"Maximum resident set size \(kbytes\): (\d+)", text).group(1))
    return f"{minutes // 60} h {minutes % 60} min", kb * 1024 / 1e9


def test_figure_2_table_is_results_paper():
    d0, d10 = by_mode(PAPER["runs"], "D0"), by_mode(PAPER["runs"], "D10")
    ref = REFERENCE["figure2_medians"]
    for mode in MODES:
        r = ref["medians"][mode]
        flat_ref = ref["flat"][mode]
        row = (
            f"| {mode} | {np.median(d0[mode]):.4f} ({r['D0']:.4f}) | {np.median(d10[mode]):.4f} ({r['D10']:.4f}) | "
            f"{flat_count(PAPER['runs'], mode)} of {d0[mode].size} ({flat_ref[0]} of {flat_ref[1]}) |"
        )
        assert row in README, row
    worst = max(
        max(np.median(v[m]) / ref["medians"][m][k], ref["medians"][m][k] / np.median(v[m]))
        for k, v in (("D0", d0), ("D10", d10))
        for m in MODES
    )
    assert f"within {np.ceil(worst * 100) / 100:.2f}x of the reference's" in README


def test_claims_table_is_results_paper():
    assert PAPER["tests"] == json.loads(json.dumps(claim_tests(PAPER["runs"])))  # the file's own tests are today's
    for t in PAPER["tests"]:
        verdict = "yes" if t["p"] < 0.01 else f"not shown at {t['n']} runs"
        extra = f"; ratio of medians {t['ratio']:.2f}" if t["claim"] == "as_low_as" else ""
        row = (
            f"| {claim_label(t)} | {t['median_a']:.4f}, {t['median_b']:.4f} | {verdict}, p = {fmt_p(t['p'])} "
            f"({t['n_way']} of {t['n']} runs{extra}) |"
        )
        assert row in README, row


def test_the_readmes_times_and_sizes_are_their_logs():
    wall, peak = wall_and_peak(ROOT / "results" / "paper" / "sweep.log")
    assert f"{wall} on two shared AMX Xeon cores, bfloat16, {peak:.1f} GB peak" in README
    wall, _ = wall_and_peak(ROOT / "docs" / "vector_width" / "paper_width512" / "sweep.log")
    assert f"ran the paper's experiment in {wall} on two AMX Xeon cores (`docs/vector_width/paper_width512/`)" in README
    quick = (ROOT / "docs" / "quick" / "sweep.log").read_text()
    m, sec = re.search(r"Elapsed \(wall clock\) time \(h:mm:ss or m:ss\): (\d+):(\d+)", quick).groups()
    assert (
        f"{int(m)} min {int(sec)} s on two AVX2 EPYC cores" in README
        and "AMD EPYC" in json.loads((ROOT / "docs" / "quick" / "results.json").read_text())["cpu"]
    )
    speed = REFERENCE["speed"]
    assert f"({speed['render_paper_h']:g} h rendering, {speed['train_paper_h_90_trainings']:g} h training" in README
    assert round(speed["render_paper_h"] + speed["train_paper_h_90_trainings"]) == 12 and "about 12 hours" in README


def test_figure_2b_names_the_median_runs_it_draws():
    chosen = PAPER["median_runs"]
    for mode in MODES:
        ranked = sorted((r["D0"], r["run"]) for r in PAPER["runs"] if r["mode"] == mode)
        assert chosen[mode] == ranked[(len(ranked) - 1) // 2][1]
    retrained = PAPER["median_runs_retrained"]
    off = max(abs(retrained["runs"][str(run)][mode]["D0"]["ratio"] - 1) for mode, run in chosen.items())
    cpu = {"AMD EPYC": "an EPYC"}.get(retrained["cpu"], retrained["cpu"])
    assert (
        f"(runs {chosen['nominal']}, {chosen['static']}, {chosen['dynamic']}, retrained from their seeds on {cpu}: "
        f"D0 within {np.ceil(off * 100):.0f}% of the recorded)"
    ) in README
    with np.load(ROOT / "results" / "paper" / "embedding_median.npz") as z:
        assert {m: int(z[f"run_{m}"]) for m in MODES} == chosen


def _paired(a: Path, b: Path, mode: str, key: str) -> tuple[np.ndarray, np.ndarray]:
    ra, rb = (json.loads((ROOT / f / "results.json").read_text())["runs"] for f in (a, b))
    x = {r["run"]: r[key] for r in ra if r["mode"] == mode}
    y = {r["run"]: r[key] for r in rb if r["mode"] == mode}
    ids = sorted(set(x) & set(y))
    return np.array([x[i] for i in ids]), np.array([y[i] for i in ids])


def test_the_defaults_tables_effects_are_the_ablations_and_sweeps():
    """docs/reference.md's table of where our defaults follow the reference: its effects are the ablation's and the
    sweeps'."""
    from scipy.stats import wilcoxon

    four_d = json.loads((ROOT / "results" / "paper_4d" / "results.json").read_text())
    s4, s5 = np.median(by_mode(four_d["runs"], "D0")["static"]), np.median(by_mode(PAPER["runs"], "D0")["static"])
    assert f"4-D: static D0 {s4:.4f} against {s5:.4f}" in REFERENCE_PAGE
    abl = Path("docs/ablation")
    x, y = _paired(abl / "no_look", abl / "defaults", "dynamic", "D0")
    assert (
        f"without the colours dynamic's D0 is {np.median(x) / np.median(y):.2f}x (medians; p = "
        f"{wilcoxon(x, y).pvalue:.2g})" in REFERENCE_PAGE
    )
    x, y = _paired(abl / "no_detail", abl / "defaults", "static", "D10")
    assert (
        f"static's D10 is lower in {np.sum(x < y)} of {x.size} ({np.median(x):.4f} against {np.median(y):.4f}, "
        f"p = {wilcoxon(x, y).pvalue:.2g})" in REFERENCE_PAGE
    )
    ps = [wilcoxon(*_paired(abl / "no_shading", abl / "defaults", m, k)).pvalue for m in MODES for k in ("D0", "D10")]
    assert f"no change shown in 8 paired runs (every p >= {np.floor(min(ps) * 100) / 100:.2f}" in REFERENCE_PAGE
    x, y = _paired(abl / "static_base_room", abl / "defaults", "static", "D0")
    assert (
        f"static D0 {np.median(x):.4f} against {np.median(y):.4f}, not shown at {x.size} runs "
        f"(p = {wilcoxon(x, y).pvalue:.2g}" in REFERENCE_PAGE
    )


def test_results_md_tables_are_what_against_reference_prints():
    """docs/results.md: its tables are `python -m mjx_space.reference`'s output on the committed sweeps, row for row."""
    page = (ROOT / "docs" / "results.md").read_text()
    out = subprocess.run(
        [
            sys.executable,
            "-m",
            "mjx_space.reference",
            "results/paper",
            "--before",
            "docs/paper_plain_look",
        ],
        cwd=ROOT,
        capture_output=True,
        text=True,
        check=True,
    ).stdout
    rows = [line for line in out.splitlines() if line.startswith("| ") and not line.startswith(("| mode |", "| claim"))]
    assert len(rows) >= 3 + 5 + 6
    missing = [row for row in rows if row not in page]
    assert not missing, f"docs/results.md differs from python -m mjx_space.reference in: {missing}"


@pytest.mark.parametrize("page", PAGES, ids=lambda p: str(p.relative_to(ROOT)))
def test_no_page_states_a_difference_not_shown_as_none(page):
    text = page.read_text().lower()
    found = [phrase for phrase in AS_EQUALITY if phrase in text]
    assert not found, f"{page.relative_to(ROOT)} says {found}: write 'no change shown (p = ...)' or the numbers"


def test_the_readmes_sizes_knob_defaults_and_projection_are_the_configs_and_files():
    """The README's smoke and quick sizes, its knobs table's defaults (read from `Config`), the EPYC's projected paper
    sweep (the bench's file) and the smoke output's shape (what `python -m mjx_space.sweep --experiment smoke` prints).
    """
    from mjx_space.config import Config
    from mjx_space.experiments import load_config

    smoke, quick, paper = load_config("smoke"), load_config("quick"), load_config("paper")
    assert f"{smoke.n_runs} runs x {len(smoke.modes)} modes at a toy size" in README
    assert quick.n_rooms * quick.n_transitions * 2 == paper.n_rooms * paper.n_transitions
    assert f"`quick` ({quick.n_runs} runs x {len(quick.modes)}\nmodes, half the paper's data" in README
    assert f"`paper` ({paper.n_runs} runs x {len(paper.modes)} modes)" in README
    d = Config()
    rows = {
        "`dim_h`": str(d.dim_h),
        "`encoder_hidden`, `predictor_hidden`": ", ".join(
            f"[{', '.join(map(str, w))}]" for w in (d.encoder_hidden, d.predictor_hidden)
        ),
        "`modes`": f"[{', '.join(d.modes)}]",
        "`look`, `world`": f"{d.look}, {d.world}",
        "`arm`, `lift`, `hop_z`, `body`": f"{d.arm}, {d.lift:g}, {d.hop_z:g}, {'none' if d.body is None else d.body}",
        "`schedule`": "[]" if not d.schedule else "?",
    }
    for key, default in rows.items():
        assert f"| {key} | {default} |" in README, key
    projected = json.loads((ROOT / "docs" / "bench" / "epyc_2026-12-17" / "project_float32.json").read_text())
    assert (
        projected["precision"] == "float32"
        and f"about {projected['projected_s']['total'] / 3600:.1f} h (the bench's projection)" in README
    )
    block = README.split("```text\n", 1)[1].split("```", 1)[0].splitlines()
    assert block[0].startswith("smoke: 100%|") and f"{smoke.n_epochs}/{smoke.n_epochs}" in block[0]
    assert [line.split()[0] for line in block[2:5]] == list(smoke.modes)
    assert [line[:28].strip() for line in block[6:11]] == [
        claim_label(t)
        for t in claim_tests([{"run": r, "mode": m, "D0": 1.0, "D10": 1.0} for r in range(2) for m in MODES])
    ]


@pytest.mark.parametrize(
    "prefix, study",
    [
        ("- **Content**", "content_same_h"),
        ("- **Content**", "content_confirm"),
        ("- **Lifetime**", "content_lifetime"),
        ("- **Lifetime**", "lifetime_continued"),
        ("- **Controls**", "controls"),
    ],
)
def test_the_readmes_content_lines_are_their_studys_reports(prefix, study):
    """The README's line on each content study: how many registered claims were tested and shown, and each one not
    shown's paired ratio (the Hodges-Lehmann estimate) with its world, from the study's report.json."""
    report = json.loads((ROOT / "docs" / study / "report.json").read_text())
    line = next(x for x in README.splitlines() if x.startswith(prefix))
    tested = [c for c in report["claims"] if c["verdict"] in ("shown", "not shown")]
    shown = sum(c["verdict"] == "shown" for c in tested)
    registered = len(json.loads((ROOT / "docs" / study / "registration.json").read_text())["claims"])
    so_far = " tested so far" if len(tested) < registered else ""
    assert f"{shown} of the {len(tested)} registered claims{so_far} shown" in line and report["family_size"] == len(
        tested
    )
    for c in tested:
        if c["verdict"] == "not shown":
            world = c["a"].split("/")[0].replace("_", " ")
            assert f"{np.exp(c['hl']):.2f} x, not shown" in line and world in line.replace("_", " "), (world, line)


def test_the_readmes_chance_level_is_the_untrained_controls():
    """The README's chance level: the untrained control's D0 median and quartiles and D10 median, from its results."""
    runs = json.loads((ROOT / "docs" / "controls" / "untrained" / "results.json").read_text())["runs"]
    d0 = np.array([r["D0"] for r in runs])
    d10 = np.array([r["D10"] for r in runs])
    q25, q75 = np.quantile(d0, [0.25, 0.75])
    assert f"gives D0 {np.median(d0):.3f} [{q25:.3f}, {q75:.3f}] and D10 {np.median(d10):.3f}" in README


def test_content_pages_similarity_table_is_study_as_shape_files():
    """docs/content.md's table of RSA, dcor, CKA and anisotropy per world: the medians of study A's shape.json."""
    page = (ROOT / "docs" / "content.md").read_text()
    for world in ("reference", "new_rooms", "plain", "ether", "checker", "replacement"):
        shapes = json.loads((ROOT / "docs" / "content_same_h" / world / "shape.json").read_text())
        cells = [np.median([shapes[r]["nominal"][k] for r in shapes]) for k in ("rsa", "dcor", "cka", "anisotropy")]
        assert f"| `{world}` | " + " | ".join(f"{v:.3f}" for v in cells) + " |" in page, world


def test_the_readmes_3d_line_is_the_registered_estimator_studys_report():
    """The README's 3-D line on `dimension_estimators`: the settings run, the claims tested and shown, and the bodies
    whose claim 1 is shown, from its report.json."""
    report = json.loads((ROOT / "docs" / "dimension_estimators" / "report.json").read_text())
    line = next(x for x in README.splitlines() if x.startswith("- **3-D**"))
    run = sum(s["runs_done"] == s["runs_planned"] for s in report["settings"].values())
    tested = [c for c in report["claims"] if c["verdict"] in ("shown", "not shown")]
    shown = [c for c in tested if c["verdict"] == "shown"]
    assert f"{run} of its {len(report['settings'])} settings run" in line
    assert f"{len(tested)} of the {len(report['claims'])} registered claims tested so far, {len(shown)} shown" in line
    names = {"lift": "the lift", "vertical": "the vertical arm", "flying": "the flying base", "jaco": "the Jaco"}
    for c in shown:
        assert names[c["a"].split("/")[0]] in line


def test_the_readmes_controls_line_gives_the_d0_claims_ratio_and_interval():
    """The README's controls line: the untrained control's paired D0 ratio and its 95% interval, the sensory
    autoencoder's D0 ratio and claims shown, and the warp's, from the three studies' reports."""
    report = json.loads((ROOT / "docs" / "controls" / "report.json").read_text())
    line = next(x for x in README.splitlines() if x.startswith("- **Controls**"))
    (d0,) = [c for c in report["claims"] if c["label"] == "D0 untrained/nominal > predict/nominal"]
    assert f"{np.exp(d0['hl']):.1f} x the trained predictor's [{np.exp(d0['hl_low']):.1f}, " in line
    assert f"{np.exp(d0['hl_high']):.1f}]" in line and f"in {d0['n_way']} of {d0['pairs']} paired runs" in line
    sensory = json.loads((ROOT / "docs" / "controls_sensory" / "report.json").read_text())
    shown = sum(c["verdict"] == "shown" for c in sensory["claims"])
    (d0,) = [c for c in sensory["claims"] if c["label"].startswith("D0 sensory_autoencoder/nominal > ")]
    assert f"a D0 {np.exp(d0['hl']):.1f} x the predictor's" in line
    assert f"(`controls_sensory`: {shown} of its {len(sensory['claims'])} registered claims shown)" in line
    warp = json.loads((ROOT / "docs" / "warp" / "report.json").read_text())
    tested = [c for c in warp["claims"] if c["verdict"] in ("shown", "not shown")]
    run = sum(x["runs_done"] == x["runs_planned"] for x in warp["settings"].values())
    room, ether = (next(c for c in tested if c["a"] == f"{w}_warp/nominal") for w in ("room", "ether"))
    assert f"D0 against p {np.exp(room['hl']):.2f} x and {np.exp(ether['hl']):.2f} x D0 against W(p)" in line
    n_shown = sum(c["verdict"] == "shown" for c in tested)
    n_set, n_claims = len(warp["settings"]), len(warp["claims"])
    assert f"(`warp`: {run} of its {n_set} settings run, {len(tested)} of the {n_claims} " in line
    assert f"registered claims tested, {n_shown} shown)" in line


@pytest.mark.parametrize("rerun", ["controls_sensory/predict", "warp/room"])
def test_a_committed_rerun_of_the_controls_predictor_gives_its_numbers_bit_for_bit(rerun):
    """docs/controls.md says that these settings, the `controls` study's `predict` config and seed run again from later
    snapshots, give its numbers bit for bit: every recorded field of every run and every run's h."""
    ours, theirs = (ROOT / "docs" / rerun, ROOT / "docs" / "controls" / "predict")
    a, b = (json.loads((f / "results.json").read_text()) for f in (ours, theirs))
    new_keys = {"n_heldout": 0, "warp": 0.0}  # added since, at their defaults
    assert {k: v for k, v in a["config"].items() if k not in new_keys or v != new_keys[k]} == b["config"]
    assert a["seed"] == b["seed"]
    drop = {"timings_s"}
    assert [{k: v for k, v in r.items() if k not in drop} for r in a["runs"]] == [
        {k: v for k, v in r.items() if k not in drop} for r in b["runs"]
    ]
    with np.load(ours / "runs_h.npz") as x, np.load(theirs / "runs_h.npz") as y:
        assert x.files == y.files and all(np.array_equal(x[k], y[k]) for k in x.files)


def test_a_retrain_that_does_not_give_the_recorded_runs_is_refused():
    """retrain.off_record: the drawn runs' D0 against their records; the paper's retrain on an EPYC passes, the
    precision sweep's, whose runs this code no longer gives (measured 2026-12-24: its drawn static 0.55 x), not."""
    from mjx_space.retrain import TOLERANCE, off_record

    retrained = PAPER["median_runs_retrained"]["runs"]
    assert off_record(retrained, PAPER["median_runs"]) == []
    ratio = lambda r: {"D0": {"ratio": r}}  # noqa: E731
    moved = {"2": {"nominal": ratio(0.9)}, "10": {"static": ratio(0.55)}, "13": {"dynamic": ratio(TOLERANCE * 1.01)}}
    assert off_record(moved, {"nominal": 2, "static": 10, "dynamic": 13}) == [
        "run 10 static: D0 0.550x the recorded",
        f"run 13 dynamic: D0 {TOLERANCE * 1.01:.3f}x the recorded",
    ]


PAGES = {
    "dimension": "dimension.md",
    "robustness": "robustness.md",
    "ablation": "ablation.md",
    "precision": "precision.md",
    "content_same_h": "content.md",
    "content_lifetime": "content.md",
    "dimension_estimators": "dimension.md",
    "controls": "controls.md",
    "controls_sensory": "controls.md",
    "warp": "controls.md",
    "content_confirm": "content.md",
    "lifetime_continued": "content.md",
    "emergence_curve": "emergence.md",
    "emergence_map": "emergence.md",
}


def standing(name: str) -> list[str]:
    """A study's row of docs/studies.md's table, from its committed report.json (which lists every setting of the entry,
    run or not) or, for a study not started, from its entry."""
    report = ROOT / "docs" / name / "report.json"
    row = [f"`{name}`", f"`docs/{PAGES[name]}`"]
    if not report.exists():
        from mjx_space.study.spec import get_study

        study = get_study(name)
        return row + [f"0 of {len(study.settings)} (not started)", str(len(study.claims)), "0", "0"]
    r = json.loads(report.read_text())
    run = sum(s["runs_done"] == s["runs_planned"] for s in r["settings"].values())
    tested = [c for c in r["claims"] if c["verdict"] in ("shown", "not shown")]
    shown = sum(c["verdict"] == "shown" for c in tested)
    return row + [f"{run} of {len(r['settings'])}", str(len(r["claims"])), str(len(tested)), str(shown)]


def test_the_table_of_studies_says_where_each_stands_as_its_report_does():
    """docs/studies.md's table: every study of the package, its settings run and its claims tested and shown, as its
    committed report.json counts them (a study without a folder in docs/: not started)."""
    from mjx_space.study.spec import load_studies

    text = (ROOT / "docs" / "studies.md").read_text()
    section = text[text.index("## Where each study stands") :]
    rows = [
        [cell.strip() for cell in line.strip("|").split("|")] for line in section.splitlines() if line.startswith("| `")
    ]
    assert rows == [standing(name) for name in load_studies()]


def test_the_readmes_emergence_line_is_the_maps_report():
    """The README's emergence line: the map's registered claims shown, and the D0 range of the paper's column (the
    paper's learning rate with the reference's widths), from the committed report.json and results."""
    report = json.loads((ROOT / "docs" / "emergence_map" / "report.json").read_text())
    line = next(x for x in README.splitlines() if x.startswith("- **Emergence**"))
    shown = sum(c["verdict"] == "shown" for c in report["claims"])
    assert f"{shown} of the {len(report['claims'])} registered claims shown" in line
    d0 = [
        np.median([r["D0"] for r in json.loads((f / "results.json").read_text())["runs"]])
        for f in (ROOT / "docs" / "emergence_map").glob("dim_h=*,lr=0.003,encoder_hidden=150x100x50,*")
    ]
    assert len(d0) == 3 and f"median D0 {min(d0):.3f} to {max(d0):.3f} at every `dim_h`" in line
