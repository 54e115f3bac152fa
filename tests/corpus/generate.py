"""Writes the fault corpus: ``specs/*.yaml`` and ``cases.yaml`` (run by tests/test_corpus.py).

Deterministic: ``python tests/corpus/generate.py`` rewrites the same files.  Each case
is a command line with placeholders ({out}, {out_after_kill}, {planar_report},
{planar_report_after_kill}, {spatial_report}, {garbage_scheduler},
{damaged:NAME} and {damaged3:NAME} (the planar and the 3-D report, damaged), {spec:NAME}, {big50})
and what it must end in: exit 0 with a
complete output, or exit 2 with one line naming ``field``.
"""

from __future__ import annotations

import copy
import json
from pathlib import Path

HERE = Path(__file__).resolve().parent
SPECS = HERE / "specs"

# The planar source declares its robot at the nominal (no envelope): these cases test input
# handling, and on the default envelope the plan would exit 3 (certified at the nominal only).
NOMINAL_ROBOT = {"latency": 0.0, "response_time": 0.008, "damping_length_factor": 1.0,
                 "friction_factor": 1.0, "tilt_noise": 0.0}
PLANAR = {"kind": "planar", "units": "in", "peg": {"width": 0.995}, "hole": {"width": 1.0},
          "force_distance": 2.0, "mu": 0.9, "initial_tilt": 0.2, "uncertainty": 0.02,
          "robot": NOMINAL_ROBOT}
SPATIAL = {"kind": "spatial", "units": "in", "peg": {"length": 1.25, "width": 1.0},
           "hole": {"length": 1.255, "width": 1.005}, "force_distance": 2.0, "mu": 0.5,
           "uncertainty": 0.02}

# Bad values written as YAML text, for numeric fields.
BAD_NUMBERS = {"str": "abc", "bool": "true", "list": "[1]", "map": "{a: 1}", "nan": ".nan",
               "inf": ".inf", "neginf": "-.inf", "neg": "-1", "huge": "1e300", "over": "1e400",
               "giant_int": "9" * 400, "giant_int2": "9" * 5000, "null": "~", "sexa": "1:30",
               "hex_str": "0b11"}
PLANAR_FIELDS = {  # path: kinds of bad value that must be refused there
    "peg.width": list(BAD_NUMBERS), "hole.width": list(BAD_NUMBERS),
    "force_distance": [k for k in BAD_NUMBERS if k != "null"], "mu": list(BAD_NUMBERS),
    "initial_tilt": list(BAD_NUMBERS), "uncertainty": [k for k in BAD_NUMBERS if k != "null"],
    "planner.tol_alpha": list(BAD_NUMBERS) + ["zero", "tiny"],
    "planner.mf_cap": list(BAD_NUMBERS), "planner.goal_depth": list(BAD_NUMBERS),
    "planner.k_paths": ["str", "nan", "neg", "huge", "giant_int", "zero", "float"],
    "passive.l1": list(BAD_NUMBERS), "passive.theta2_deg": ["str", "nan", "inf", "list", "rev"],
    "simulation.force": ["str", "nan", "inf", "neg", "huge", "zero"],
    "simulation.dt": ["nan", "inf", "neg", "zero", "big"],
    "simulation.timeout": ["nan", "inf", "neg", "huge"],
}
SPATIAL_FIELDS = {
    "peg.length": list(BAD_NUMBERS), "peg.width": list(BAD_NUMBERS),
    "hole.width": ["str", "nan", "inf", "neg", "huge", "giant_int"],
    "force_distance": list(BAD_NUMBERS) + ["zero"], "mu": list(BAD_NUMBERS),
    "planner.goal_depth": ["str", "nan", "inf", "neg", "huge", "zero"],
    "planner.grid": ["str", "nan", "zero", "huge", "float"],
    "planner.weights.step": ["str", "nan", "inf", "neg", "huge"],
    "tool.force": ["str", "nan", "inf", "neg", "zero", "huge"],
    "tool.offset": ["str", "nan", "inf", "list"],
    "simulation.ramp": ["nan", "inf", "neg"],
    "start.angles.tx": ["str", "nan", "inf", "huge"],
}
EXTRA_VALUES = {"zero": "0", "tiny": "1e-12", "float": "2.5", "big": "0.01", "rev": "[80, 40]"}


def _set(d: dict, path: str, value) -> None:
    keys = path.split(".")
    for k in keys[:-1]:
        d = d.setdefault(k, {})
    d[keys[-1]] = value


MARK = "__VALUE__"


def _text(spec: dict, raw: str | None = None) -> str:
    text = json.dumps(spec, ensure_ascii=False)  # JSON is YAML; keeps the file one line
    if raw is not None:
        text = text.replace(json.dumps(MARK), raw)
    return text + "\n"


def _vector_value(path: str, kind: str) -> str:
    raw = {**BAD_NUMBERS, **EXTRA_VALUES}[kind]
    if path.endswith(("theta2_deg", "offset")):
        if kind in ("list", "rev"):
            return "[1, 2, 3, 4]" if kind == "list" else EXTRA_VALUES["rev"]
        return f"[{raw}, 1, 2]" if path.endswith("offset") else f"[{raw}, 80]"
    return raw


def field_cases() -> list[tuple[str, str, str]]:
    out = []
    for base, fields, prefix in ((PLANAR, PLANAR_FIELDS, "planar"), (SPATIAL, SPATIAL_FIELDS,
                                                                       "spatial")):
        for path, kinds in fields.items():
            for kind in kinds:
                spec = copy.deepcopy(base)
                _set(spec, path, MARK)
                name = f"{prefix}__{path.replace('.', '_')}__{kind}"
                expect = path.rsplit(".", 1)[0] if path.startswith("start.angles") else path
                if path in ("tool.offset", "passive.theta2_deg") and kind in ("nan", "inf", "str"):
                    expect = path  # an element of the list: [i] follows, startswith holds
                out.append((name, _text(spec, _vector_value(path, kind)), expect))
    return out


def _dump(base: dict, **changes) -> str:
    spec = copy.deepcopy(base)
    for k, v in changes.items():
        _set(spec, k.replace("__", "."), v)
    return _text(spec)


RAW = {  # name: (text, field the error must name; None: the spec is valid and plans)
    "dup_top_mu": ("kind: planar\nunits: in\npeg: {width: 0.995}\nhole: {width: 1.0}\n"
                   "force_distance: 2.0\nmu: 0.9\nmu: 0.1\n", "mu"),
    "dup_peg_width": ("kind: planar\nunits: in\npeg:\n  width: 0.995\n  width: 0.5\n"
                      "hole: {width: 1.0}\nforce_distance: 2.0\nmu: 0.9\n", "peg.width"),
    "dup_section": ("kind: planar\nunits: in\npeg: {width: 0.995}\nhole: {width: 1.0}\n"
                    "force_distance: 2.0\nmu: 0.9\nplanner: {k_paths: 2}\nplanner: {k_paths: 3}\n",
                    "planner"),
    "dup_kind": ("kind: planar\nkind: spatial\nunits: in\n", "kind"),
    "dup_flow": ("{kind: planar, kind: planar}\n", "kind"),
    "alias_bomb": ("a: &a [1,1,1,1,1,1,1,1,1]\n" + "".join(
        f"{c}: &{c} [*{p},*{p},*{p},*{p},*{p},*{p},*{p},*{p},*{p}]\n"
        for p, c in zip("abcdefgh", "bcdefghi", strict=True)) + "kind: planar\n", "a"),
    "alias_simple": ("kind: planar\nunits: in\npeg: &p {width: 0.995}\nhole: *p\n", "peg"),
    "deep_lists": ("kind: planar\nx: " + "[" * 500 + "]" * 500 + "\n", "x"),
    "deep_lists_3000": ("kind: planar\nx: " + "[" * 3000 + "]" * 3000 + "\n", ""),
    "deep_block": ("kind: planar\nx:\n" + "".join("  " * i + f"k{i}:\n" for i in range(1, 60))
                   + "  " * 60 + "v: 1\n", "x"),
    "deep_maps": ("kind: planar\nx: " + "{a: " * 100 + "1" + "}" * 100 + "\n", "x"),
    "two_documents": (_dump(PLANAR) + "---\n" + _dump(PLANAR), "spec"),
    "top_list": ("[1, 2]\n", "spec"),
    "top_scalar": ("42\n", "spec"),
    "empty": ("", "spec"),
    "comment_only": ("# nothing\n", "spec"),
    "malformed": ("kind: planar\npeg: {width: [\n", "spec"),
    "tab_indent": ("kind: planar\npeg:\n\twidth: 1\n", "spec"),
    "python_tag": ("kind: !!python/object/apply:os.system ['true']\n", "kind"),
    "custom_tag": ("kind: planar\nmu: !foo 0.5\n", "mu"),
    "binary_tag": ("kind: planar\nmu: !!binary aGVsbG8=\n", "mu"),
    "set_tag": ("kind: planar\nmu: !!set {a: null}\n", "mu"),
    "complex_key": ("? [a, b]\n: 1\nkind: planar\n", "spec"),
    "merge_key": ("kind: planar\nunits: in\n<<: {mu: 0.9}\n", "<<"),
    "nul_byte": ("kind: planar\x00\n", "spec"),
    "long_string": (_dump(PLANAR, name="n" * 5000), "name"),
    "long_key": ("kind: planar\nunits: in\n" + "k" * 5000 + ": 1\n", "spec"),
    "long_key_explicit": ("kind: planar\nunits: in\n? " + "k" * 5000 + "\n: 1\n", "k" * 10),
    "many_keys": ("kind: planar\nunits: in\n" + "".join(f"k{i}: {i}\n" for i in range(2000)),
                  "k0"),
    "planar_tool": (_dump(PLANAR, tool={"force": 1.0}), "tool"),
    "planar_start": (_dump(PLANAR, start={"configuration": "garbage"}), "start"),
    "planar_tool_garbage": (_dump(PLANAR, tool="garbage"), "tool"),
    "planar_sim_garbage": (_dump(PLANAR, simulation={"colour": 1}), "simulation.colour"),
    "planar_sim_list": (_dump(PLANAR, simulation=[1]), "simulation"),
    "planar_passive_garbage": (_dump(PLANAR, passive={"l3": 1}), "passive.l3"),
    "planar_clearance_1e-300": (_dump({**PLANAR, "hole": {"clearance": 1e-300}}), "hole.clearance"),
    "planar_clearance_1e-12": (_dump({**PLANAR, "hole": {"clearance": 1e-12}}), "hole.clearance"),
    "planar_hole_round_equal": (_dump({**PLANAR, "hole": {"width": 0.9950000000001}}),
                                "hole.width"),
    "planar_tilt_20_rad": (_dump(PLANAR, initial_tilt=20), "initial_tilt"),
    "planar_tilt_100_deg": (_dump(PLANAR, initial_tilt=100, angle_units="deg"), "initial_tilt"),
    "planar_mu_1e300": (_dump(PLANAR, mu=1e300), "mu"),
    "planar_L_1e300": (_dump(PLANAR, force_distance=1e300), "force_distance"),
    "planar_width_1e300": (_dump(PLANAR, peg={"width": 1e300}), "peg.width"),
    "planar_width_1e-300": (_dump(PLANAR, peg={"width": 1e-300}), "peg.width"),
    "planar_units_m_tiny": (_dump({**PLANAR, "units": "m", "peg": {"width": 1e-7},
                                   "hole": {"width": 2e-7}}), "peg.width"),
    "planar_kind_list": (_dump(PLANAR, kind=["planar"]), "kind"),
    "planar_units_list": (_dump(PLANAR, units=["in"]), "units"),
    "planar_costs_nan": ("kind: planar\nunits: in\npeg: {width: 0.995}\nhole: {width: 1.0}\n"
                         "force_distance: 2.0\nmu: 0.9\nplanner: {costs: {contact made: .nan}}\n",
                         "planner.costs.contact made"),
    "planar_costs_unknown": (_dump(PLANAR, planner={"costs": {"teleport": 1}}),
                             "planner.costs.teleport"),
    "planar_passive_l1_1e300": (_dump(PLANAR, passive={"l1": 1e300}), "passive.l1"),
    "planar_passive_inf": ("kind: planar\nunits: in\npeg: {width: 0.995}\nhole: {width: 1.0}\n"
                           "force_distance: 2.0\nmu: 0.9\npassive: {theta2_deg: [0, .inf]}\n",
                           "passive.theta2_deg"),
    "planar_goal_depth_inf": ("kind: planar\nunits: in\npeg: {width: 0.995}\nhole: {width: 1.0}\n"
                              "force_distance: 2.0\nmu: 0.9\nplanner: {goal_depth: .inf}\n",
                              "planner.goal_depth"),
    "spatial_passive": (_dump(SPATIAL, passive={"l1": -5}), "passive"),
    "spatial_initial_tilt": (_dump(SPATIAL, initial_tilt=0.2), "initial_tilt"),
    "spatial_L_zero": (_dump(SPATIAL, force_distance=0), "force_distance"),
    "spatial_L_too_long": (_dump(SPATIAL, force_distance=5.0), "force_distance"),
    "spatial_tiny_peg": (_dump({**SPATIAL, "peg": {"length": 0.01, "width": 0.01},
                                "hole": {"clearance": 0.005}}), "force_distance"),
    "spatial_tiny_peg_short_L": (_dump({**SPATIAL, "peg": {"length": 0.01, "width": 0.01},
                                        "hole": {"clearance": 0.005}, "force_distance": 0.02}),
                                 "hole"),
    "spatial_long_peg": (_dump({**SPATIAL, "peg": {"length": 3.0, "width": 0.5},
                                "hole": {"length": 3.005, "width": 0.505}, "force_distance": 2.5}),
                         "force_distance"),
    "spatial_l_below_w": (_dump({**SPATIAL, "peg": {"length": 0.5, "width": 1.0},
                                 "hole": {"clearance": 0.005}}), "peg.length"),
    "spatial_clearance_1e-12": (_dump({**SPATIAL, "hole": {"clearance": 1e-12}}),
                                "hole.clearance"),
    "spatial_clearance_map_bad": (_dump({**SPATIAL, "hole": {"clearance": {"length": 0.005}}}),
                                  "hole.clearance.width"),
    "spatial_tool_offset_nan": ("kind: spatial\nunits: in\npeg: {length: 1.25, width: 1.0}\n"
                                "hole: {length: 1.255, width: 1.005}\nforce_distance: 2.0\n"
                                "mu: 0.5\ntool: {offset: [.nan, 0, 0]}\n", "tool.offset"),
    "spatial_tool_axes_bad": (_dump(SPATIAL, tool={"axes": ["x", "x", "q"]}), "tool.axes"),
    "spatial_tool_axes_twice": (_dump(SPATIAL, tool={"axes": ["x", "x", "z"]}), "tool.axes"),
    "spatial_start_garbage": (_dump(SPATIAL, start={"configuration": "garbage"}),
                              "start.configuration"),
    "spatial_start_state_notation": (_dump(SPATIAL, start={"configuration": "SE--:TEy0"}),
                                     "start"),
    "spatial_start_params_str": (_dump(SPATIAL, start={"parameters": {"a": "x"}}),
                                 "start.parameters.a"),
    "spatial_start_both": (_dump(SPATIAL, start={"parameters": {"a": 1}, "angles": {"tx": 0}}),
                           "start"),
    "spatial_weights_unknown": (_dump(SPATIAL, planner={"weights": {"speed": 1}}),
                                "planner.weights.speed"),
    "spatial_formulation_bad": (_dump(SPATIAL, planner={"formulation": "magic"}),
                                "planner.formulation"),
    "spatial_k_paths_big": (_dump(SPATIAL, planner={"k_paths": 11}), "planner.k_paths"),
    "spatial_mu_1e300": (_dump(SPATIAL, mu=1e300), "mu"),
    "spatial_l1_1e300": (_dump(SPATIAL, peg={"length": 1e300, "width": 1.0}), "peg.length"),
    # valid specs that must plan (exit 0)
    "ok_planar_mu_1e-3": ("kind: planar\nunits: in\npeg: {width: 0.995}\nhole: {width: 1.0}\n"
                          "force_distance: 2.0\nmu: 1e-3\ninitial_tilt: 0.2\n", None),
    "ok_planar_mu_0": (_dump(PLANAR, mu=0), None),
    "ok_planar_mm": (_dump({**PLANAR, "units": "mm", "peg": {"width": 25.273},
                            "hole": {"clearance": 0.127}, "force_distance": 50.8,
                            "uncertainty": 0.5}), None),
    "ok_planar_deg": (_dump(PLANAR, initial_tilt=11.5, angle_units="deg"), None),
    "ok_planar_comments": ("# a spec\n" + "".join(f"# {'c' * 70}\n" for i in range(5000))
                           + _dump(PLANAR), None),
    "ok_planar_options": (_dump(PLANAR, planner={"k_paths": 2, "tol_alpha": 0.01,
                                                 "costs": {"contact made": 2}},
                                simulation={"force": 5.0}), None),
    "ok_planar_no_tilt": (_dump({k: v for k, v in PLANAR.items() if k != "initial_tilt"}), None),
}


# Round 3 of hard input (issue 22): fields that only one kind of spec has, named as the
# spec names them.
RAW.update({
    "spatial_controller_planar_range": (
        _dump(SPATIAL, controller={"rotational_damping_length_range": [1, 2]}),
        "controller.rotational_damping_length_range"),
    "spatial_start_parameter_unknown": (
        _dump(SPATIAL, start={"configuration": "SE--/C00", "parameters": {"nosuch": 1}}),
        "start.parameters.nosuch"),
})


def raw_cases() -> list[tuple[str, str, str | None]]:
    return [(n, t, f) for n, (t, f) in RAW.items()]


def round3_cases(P: str) -> list[dict]:
    """The CLI classes of issue 22 that a corpus case can hold (the silent scheduler's 10 s,
    the API, a full disk and a closed pipe have their own tests)."""
    sweep = ["sweep", P, "--trials", "0", "-o", "{out}", "--quiet"]
    cases = [{"id": f"round3_vary_{i}", "argv": sweep + ["--vary", v], "field": "--vary"}
             for i, v in enumerate(("mu=0.3,,0.5", "mu=,0.5", "mu=0.5,"))]
    cases += [
        {"id": "round3_sweep_garbage_scheduler", "argv": sweep + ["--vary", "mu=0.5", "--scheduler",
                                                                  "{garbage_scheduler}"],
         "field": "--scheduler"},
        {"id": "round3_simulate_garbage_scheduler",
         "argv": ["simulate", "{planar_report}", "--trials", "2", "--quiet", "--scheduler",
                  "{garbage_scheduler}"], "field": "--scheduler"},
        {"id": "round3_sweep_workers_zero", "argv": sweep + ["--vary", "mu=0.5", "--workers", "0"],
         "field": "--workers"},
        {"id": "round3_export_graphml_planar", "argv": ["export", "{planar_report}", "--mjcf",
                                                        "--graphml", "--quiet"], "field": "--graphml"},
        {"id": "round3_export_out_unmakeable", "argv": ["export", "{planar_report}", "--mjcf", "-o",
                                                        "/proc/nope/x", "--quiet"], "field": "--out"},
        {"id": "round3_plan_reclaims_killed_staging",
         "argv": ["plan", P, "-o", "{out_after_kill}", "--quiet", "--no-figures"], "expect": 0,
         "files": ["report.yaml"]},
        {"id": "round3_check_reclaims_killed_staging",
         "argv": ["check", "{planar_report_after_kill}", "--samples", "10", "--quiet"],
         "expect": "0or3", "report_files": ["certification.yaml"]},
    ]
    return cases


def _plan_option_cases(cases: list[dict], P: str, S: str) -> None:
    """Cases appended to ``cases`` (ids numbered by its length): plan options."""
    plan = ["plan"]
    cases += [
        # plan options
        {"id": "plan_out_empty", "argv": plan + [P, "--out", "", "--quiet"], "field": "--out"},
        {"id": "plan_out_is_file", "argv": plan + [P, "--out", "{file}", "--quiet"], "field": "--out"},
        {"id": "plan_out_foreign", "argv": plan + [P, "--out", "{foreign}", "--quiet"],
         "field": "--out"},
        {"id": "plan_out_readonly", "argv": plan + [P, "--out", "/proc/chamferless-out", "--quiet"],
         "field": "--out"},
        {"id": "plan_out_symlink", "argv": plan + [P, "--out", "{symlink}", "--quiet"],
         "field": "--out"},
        {"id": "plan_out_root", "argv": plan + [P, "--out", "/", "--quiet"], "field": "--out"},
        {"id": "plan_no_spec", "argv": plan + ["--out", "{out}"], "field": "spec"},
        {"id": "plan_missing_spec", "argv": plan + ["/nonexistent.yaml", "--out", "{out}"],
         "field": "spec"},
        {"id": "plan_spec_is_dir", "argv": plan + ["/tmp", "--out", "{out}"], "field": "spec"},
        {"id": "plan_big50", "argv": plan + ["{big50}", "--out", "{out}"], "field": "spec"},
        {"id": "plan_non_utf8", "argv": plan + ["{nonutf8}", "--out", "{out}"], "field": "spec"},
        {"id": "plan_planar_weight", "argv": plan + [P, "--out", "{out}", "--weight", "step=1"],
         "field": "--weight"},
        {"id": "plan_planar_formulation", "argv": plan + [P, "--out", "{out}", "--formulation", "lp"],
         "field": "--formulation"},
        {"id": "plan_refine_missing", "argv": plan + ["--refine-from", "/nonexistent", "--out",
                                                      "{out}"], "field": "REPORT"},
        {"id": "plan_refine_unsimulated", "argv": plan + ["--refine-from", "{planar_report}",
                                                          "--out", "{out}", "--quiet"],
         "field": "--refine-from"},
        {"id": "plan_refine_kind_mismatch", "argv": plan + [S, "--refine-from", "{planar_report}",
                                                            "--out", "{out}", "--quiet"],
         "field": "--refine-from"},
        {"id": "plan_ok_figures", "argv": plan + [P, "--out", "{out}", "--quiet"], "expect": 0,
         "files": ["report.yaml", "report.md", "step1_region.png"]},
        {"id": "plan_ok_progress", "argv": plan + [P, "--out", "{out}", "--no-figures"], "expect": 0,
         "files": ["report.yaml", "report.md"]},
        {"id": "plan_ok_replan_drops_stale", "argv": plan + [P, "--out", "{stale}", "--quiet",
                                                              "--no-figures"], "expect": 0,
         "files": ["report.yaml", "report.md"], "absent": ["simulation.yaml", "certification.yaml",
                                                          "old.png"]},
        {"id": "plan_spatial_ok", "argv": plan + [S, "--out", "{out}", "--quiet", "--no-figures",
                                                  "--weight", "step=2", "--start", "thesis",
                                                  "--formulation", "thesis"],
         "expect": 0, "files": ["report.yaml", "report.md"]},
    ]
    for w in ("step=nan", "step=inf", "step=1e308", "step=-1", "foo=1", "step", "step=abc",
              "step=" + "9" * 500, "break=-inf"):
        cases.append({"id": f"plan_weight_{len(cases)}", "argv": plan + [S, "--out", "{out}",
                                                                          "--weight", w, "--quiet"],
                      "field": "--weight"})
    cases.append({"id": "plan_formulation_bad", "argv": plan + [S, "--out", "{out}", "--formulation",
                                                                "magic"], "field": "argparse"})


def _plan_added_cases(cases: list[dict], P: str, S: str) -> None:
    """Cases appended to ``cases`` (ids numbered by its length): the options and commands
    added with issues 10, 11, 13 and 14."""
    plan = ["plan"]
    # the options and commands added with issues 10, 11, 13 and 14
    cases += [
        {"id": "plan_verify_zero", "argv": plan + [P, "--out", "{out}", "--verify", "0"],
         "field": "--verify"},
        {"id": "plan_verify_huge", "argv": plan + [S, "--out", "{out}", "--verify", "99999"],
         "field": "--verify"},
        {"id": "plan_verify_nan", "argv": plan + [P, "--out", "{out}", "--verify", "nan"],
         "field": "argparse"},
        {"id": "plan_start_planar", "argv": plan + [P, "--out", "{out}", "--start", "thesis"],
         "field": "--start"},
        {"id": "plan_start_bad", "argv": plan + [S, "--out", "{out}", "--start", "magic"],
         "field": "argparse"},
        {"id": "plan_exact_spatial", "argv": plan + [S, "--out", "{out}", "--formulation", "exact"],
         "field": "--formulation"},
        {"id": "plan_format_bad", "argv": plan + [P, "--out", "{out}", "--format", "xml"],
         "field": "argparse"},
        {"id": "plan_ok_json", "argv": plan + [P, "-o", "{out}", "--quiet", "--no-figures", "--format",
                                               "json"], "expect": 0, "files": ["report.yaml"]},
        {"id": "plan_spatial_chosen_start", "argv": plan + [S, "--out", "{out}", "--quiet"],
         "expect": "0or3", "files": ["report.yaml", "report.md"]},
        {"id": "check_format_json", "argv": ["check", "{planar_report}", "--samples", "10", "--quiet",
                                             "--format", "json"], "expect": "0or3"},
        {"id": "simulate_min_rate_bad", "argv": ["simulate", "{planar_report}", "--min-rate", "2"],
         "field": "--min-rate"},
        {"id": "simulate_min_rate_nan", "argv": ["simulate", "{planar_report}", "--min-rate", "nan"],
         "field": "--min-rate"},
        {"id": "simulate_batch_without_scheduler", "argv": ["simulate", "{planar_report}", "--batch",
                                                            "5"], "field": "--batch"},
        {"id": "simulate_scheduler_bad", "argv": ["simulate", "{planar_report}", "--scheduler",
                                                  "http://x"], "field": "--scheduler"},
        {"id": "configs_ok", "argv": ["configs"], "expect": 0},
        {"id": "configs_json", "argv": ["configs", "--format", "json"], "expect": 0},
        {"id": "configs_path_unknown", "argv": ["configs", "--path", "no-such-spec"], "field": "spec"},
        {"id": "export_nothing", "argv": ["export", "{planar_report}"], "field": "export"},
        {"id": "export_missing", "argv": ["export", "/nonexistent", "--mjcf"], "field": "REPORT"},
        {"id": "export_out_file", "argv": ["export", "{planar_report}", "--mjcf", "--out", "{file}"],
         "field": "--out"},
        {"id": "export_ok_mjcf", "argv": ["export", "{planar_report}", "--mjcf", "--quiet"],
         "expect": 0, "report_files": ["setup.xml"]},
        {"id": "export_graph_spatial", "argv": ["export", "{spatial_report}", "--graphml", "--quiet"],
         "expect": 0, "report_files": ["graph.graphml", "graph.png"]},
    ]


def _sweep_cases(cases: list[dict], P: str, S: str) -> None:
    """Cases appended to ``cases`` (ids numbered by its length): sweep."""
    for v, field in (("mu", "--vary"), ("mu=0:1", "--vary"), ("mu=1:0:0.1", "--vary"),
                     ("mu=nan,1", "--vary"), ("mu=0:1e308:1e-308", "--vary"), ("kind=1,2", "--vary"),
                     ("nosuch=1,2", "--vary"), ("1x=0,1", "--vary"), ("mu=0:1e6:1e-6", "--vary")):
        cases.append({"id": f"sweep_{len(cases)}", "argv": ["sweep", P, "--vary", v, "-o", "{out}",
                                                            "--quiet"], "field": field})
    cases += [
        {"id": "sweep_no_vary", "argv": ["sweep", P, "-o", "{out}"], "field": "argparse"},
        {"id": "sweep_trials_neg", "argv": ["sweep", P, "--vary", "mu=0.5", "-o", "{out}", "--trials",
                                            "-1"], "field": "--trials"},
        {"id": "sweep_workers_zero", "argv": ["sweep", P, "--vary", "mu=0.5", "-o", "{out}",
                                              "--workers", "0"], "field": "--workers"},
        {"id": "sweep_scheduler_bad", "argv": ["sweep", P, "--vary", "mu=0.5", "-o", "{out}",
                                               "--scheduler", "nowhere"], "field": "--scheduler"},
        {"id": "sweep_sample_zero", "argv": ["sweep", P, "--vary", "mu=0.1:0.9:0.1", "-o", "{out}",
                                             "--sample", "0"], "field": "--sample"},
        {"id": "sweep_first_point_refused", "argv": ["sweep", P, "--vary", "mu=-1,0.5", "-o", "{out}"],
         "field": "--vary"},
    ]


def _study_cases(cases: list[dict], P: str, S: str) -> None:
    """Cases appended to ``cases`` (ids numbered by its length): study."""
    # study
    for v, field in (("mu=0:1e308:1e-308", "--vary"), ("mu=0:1:0", "--vary"), ("mu=1:0:0.1", "--vary"),
                     ("mu=nan:1:0.1", "--vary"), ("mu=0:inf:1", "--vary"), ("mu=-1:1:0.5", "--vary"),
                     ("mu=0:20:5", "--vary"), ("speed=0:1:0.1", "--vary"), ("mu", "--vary"),
                     ("mu=0:1", "--vary"), ("mu=a:b:c", "--vary"), ("clearance=0:0.01:0.005", "--vary"),
                     ("clearance=1e-300:1e-300:1", "--vary"), ("L=-1:1:1", "--vary"),
                     ("L=0:1e300:1e299", "--vary"), ("mu=0:1:1e-9", "--vary"),
                     ("mu=0:1:0.1:5", "--vary")):
        cases.append({"id": f"study_{len(cases)}", "argv": ["study", P, "--vary", v, "--out", "{out}",
                                                            "--quiet"], "field": field})
    cases += [
        {"id": "study_spatial", "argv": ["study", S, "--vary", "mu=0:1:0.5", "--out", "{out}"],
         "field": "kind"},
        {"id": "study_out_empty", "argv": ["study", P, "--vary", "mu=0:1:0.5", "--out", ""],
         "field": "--out"},
        {"id": "study_ok_mu", "argv": ["study", P, "--vary", "mu=0.2:0.6:0.2", "--out", "{out}",
                                       "--quiet"], "expect": 0,
         "files": ["study.yaml", "study.md", "study_area.png"]},
        {"id": "study_ok_clearance", "argv": ["study", P, "--vary", "clearance=0.005:0.01:0.005",
                                              "--out", "{out}"], "expect": 0, "files": ["study.yaml"]},
        {"id": "study_ok_L", "argv": ["study", P, "--vary", "L=1:2:1", "--out", "{out}", "--quiet"],
         "expect": 0, "files": ["study.yaml"]},
    ]


def _state_cases(cases: list[dict], P: str, S: str) -> None:
    """Cases appended to ``cases`` (ids numbered by its length): state."""
    # state
    for opt, val in (("--alpha", "nan"), ("--alpha", "inf"), ("--alpha", "1e308"), ("--alpha", "abc"),
                     ("--beta", "nan"), ("--beta", "-inf"), ("--beta", "4")):
        cases.append({"id": f"state_{len(cases)}", "argv": ["state", "--thesis-case", "1", opt, val],
                      "field": "argparse"})
    for extra, field in ((["--config", "garbage"], "--config"),
                         (["--config", "SE--:TEy0", "--params", "a=nan"], "--params.a"),
                         (["--thesis-case", "1", "--rates", "ap=1e308"], "--rates.ap"),
                         (["--thesis-case", "1", "--rates", "ap"], "--rates"),
                         (["--thesis-case", "1", "--phi", "9=0.1"], "--phi"),
                         (["--thesis-case", "1", "--phi", "1=nan"], "--phi.1"),
                         (["--thesis-case", "1", "--angles", "tx=inf"], "--angles.tx"),
                         (["--thesis-case", "1", "--angles", "qq=1"], "--angles"),
                         ([], "--config"),
                         (["{spec:planar_ok}", "--thesis-case", "1"], "spec"),
                         (["{spec:dup_top_mu}", "--thesis-case", "1"], "mu"),
                         (["--thesis-case", "9"], "argparse"),
                         (["--thesis-case", "1", "--format", "xml"], "argparse"),
                         (["--thesis-case", "1", "--plot", ""], "--plot"),
                         (["--config", "SE--:TEy0,BEy-:TExl", "--params", "a=0.1"], None)):
        cases.append({"id": f"state_{len(cases)}", "argv": ["state"] + extra, "field": field})
    for extra in (["--thesis-case", "1"], ["--thesis-case", "2", "--format", "json"],
                  ["--thesis-case", "3", "--format", "yaml"], ["--thesis-case", "4"],
                  ["--thesis-case", "1", "--alpha", "0.1", "--beta", "-0.2"],
                  ["--thesis-case", "1", "--plot", "{out}"],
                  [S, "--thesis-case", "1", "--format", "json"],
                  ["--config", "SE--:TEy0,BEy-:TExl"], ["--config", "SE--/C00,BEx-/C0w"]):
        case = {"id": f"state_ok_{len(cases)}", "argv": ["state"] + extra, "expect": 0}
        if "--plot" in extra:
            case["files"] = ["breaking_contact.png", "sliding_surfaces.png"]
        cases.append(case)


def _enumerate_cases(cases: list[dict], P: str, S: str) -> None:
    """Cases appended to ``cases`` (ids numbered by its length): enumerate."""
    # enumerate
    for extra in (["--dim", "2"], ["--dim", "3", "--format", "json"], ["--dim", "2", "--format", "csv"],
                  ["--dim", "2", "--format", "yaml"], ["--group-by", "type"], ["--group-by", "dof"],
                  ["--group-by", "contacts", "--format", "csv"], ["--group-by", "orbit", "--dim", "2"],
                  ["--rules", "literal"], ["--max-contacts", "2"], ["--columns", "all"],
                  ["--shape", "square"], ["--kinds", "edge-edge"]):
        cases.append({"id": f"enumerate_ok_{len(cases)}", "argv": ["enumerate"] + extra,
                      "expect": "0or2"})
    for extra in (["--dim", "4"], ["--format", "xml"], ["--rules", "magic"], ["--max-contacts", "-1"],
                  ["--max-contacts", "99999999999999999999999"], ["--max-contacts", "nan"],
                  ["--kinds", "teleport"], ["--columns", "bad"], ["--shape", "circle"],
                  ["--dim", "2", "--columns", "all"], ["--group-by", "colour"]):
        cases.append({"id": f"enumerate_bad_{len(cases)}", "argv": ["enumerate"] + extra,
                      "expect": 2})


def _report_cases(cases: list[dict], P: str, S: str) -> None:
    """Cases appended to ``cases`` (ids numbered by its length): check and simulate on good
    and damaged reports."""
    # check and simulate on good and damaged reports
    for cmd, extra in (("check", ["--samples", "10"]), ("simulate", ["--trials", "1", "--quiet"])):
        for dmg in ("non_utf8", "spec_list", "strategy_list", "steps_int", "no_ic_config",
                    "not_a_report", "alias_bomb", "empty", "wrench_nan", "spec_bad_mu",
                    "steps_str_items", "options_list", "truncated"):
            cases.append({"id": f"{cmd}_damaged_{dmg}", "argv": [cmd, f"{{damaged:{dmg}}}"] + extra,
                          "expect": 2})
        # seen only through the integrity mark (issue 22, item 14), planar and 3-D
        for src in ("damaged", "damaged3"):
            for dmg in ("half_lines", "unmarked", "edited_unmarked"):
                cases.append({"id": f"{cmd}_{src}_{dmg}", "argv": [cmd, f"{{{src}:{dmg}}}"] + extra,
                              "field": "REPORT"})
        cases += [
            {"id": f"{cmd}_missing", "argv": [cmd, "/nonexistent"] + extra, "field": "REPORT"},
            {"id": f"{cmd}_empty_dir", "argv": [cmd, "{out_empty}"] + extra, "field": "REPORT"},
        ]
    cases += [
        {"id": "check_samples_low", "argv": ["check", "{planar_report}", "--samples", "5"],
         "field": "--samples"},
        {"id": "check_samples_high", "argv": ["check", "{planar_report}", "--samples", "1000000"],
         "field": "--samples"},
        {"id": "check_samples_nan", "argv": ["check", "{planar_report}", "--samples", "nan"],
         "field": "argparse"},
        {"id": "check_ok_planar", "argv": ["check", "{planar_report}", "--samples", "10"],
         "expect": "0or3",
         "report_files": ["certification.yaml"]},
        {"id": "check_ok_via_symlink", "argv": ["check", "{report_link}", "--samples", "10"],
         "expect": "0or3"},
        {"id": "check_ok_spatial", "argv": ["check", "{spatial_report}", "--samples", "10"],
         "expect": "0or3", "report_files": ["certification.yaml"]},
        {"id": "simulate_trials_zero", "argv": ["simulate", "{planar_report}", "--trials", "0"],
         "field": "--trials"},
        {"id": "simulate_seed_neg", "argv": ["simulate", "{planar_report}", "--seed", "-1"],
         "field": "--seed"},
        {"id": "simulate_workers_zero", "argv": ["simulate", "{planar_report}", "--workers", "0"],
         "field": "--workers"},
        {"id": "simulate_workers_many", "argv": ["simulate", "{planar_report}", "--workers", "9999"],
         "field": "--workers"},
        {"id": "simulate_trials_float", "argv": ["simulate", "{planar_report}", "--trials", "1.5"],
         "field": "argparse"},
        {"id": "simulate_ok_planar", "argv": ["simulate", "{planar_report}", "--trials", "1",
                                              "--quiet"], "expect": 0,
         "report_files": ["simulation.yaml", "simulation.md", "depth_vs_time.png"]},
        {"id": "simulate_ok_workers", "argv": ["simulate", "{planar_report}", "--trials", "2",
                                               "--seed", "3", "--workers", "2", "--quiet"],
         "expect": 0, "report_files": ["simulation.yaml"]},
        {"id": "version", "argv": ["--version"], "expect": 0},
        {"id": "no_command", "argv": [], "field": "argparse"},
        {"id": "bad_command", "argv": ["teleport"], "field": "argparse"},
    ]
    for cmd in ("plan", "study", "state", "enumerate", "check", "simulate"):
        cases.append({"id": f"help_{cmd}", "argv": [cmd, "--help"], "expect": 0})


def cli_cases() -> list[dict]:
    P, S = "{spec:planar_ok}", "{spec:spatial_ok}"
    cases: list[dict] = []
    for add in (_plan_option_cases, _plan_added_cases, _sweep_cases, _study_cases, _state_cases,
                _enumerate_cases, _report_cases):
        add(cases, P, S)
    return cases + round3_cases(P)


def api_cases() -> list[dict]:
    """Calls of planner.api with bad arguments (issue 22, items 4-6): each must raise an
    InputError (or SpecError) whose one-line message starts with ``field``, never SystemExit.
    Arguments use the same placeholders as the command lines."""
    rep = "{planar_report}"
    calls = [("simulate", [rep], {"trials": 1.5}, "trials"),
             ("simulate", [rep], {"seed": "x"}, "seed"),
             ("simulate", [rep], {"workers": 0}, "workers"),
             ("check", [rep], {"samples": "x"}, "samples"),
             ("check", [rep], {"samples": 2.5}, "samples"),
             ("check", [rep], {"samples": float("nan")}, "samples"),
             ("check", [None], {}, "plan"),
             ("simulate", ["x"], {}, "REPORT"),
             ("check", ["{damaged:half_lines}"], {}, "REPORT"),
             ("plan", ["{spec:planar_ok}"], {"formulation": "bogus"}, "formulation"),
             ("load_spec", ["x" * 5000], {}, "spec"),
             ("load_spec", ["no-such-shipped-spec"], {}, "spec"),
             ("realizable", ["{spec:spatial_ok}"], {"workers": 0}, "workers")]
    return [{"id": f"api_{name}_{i}", "api": name, "args": args, "kwargs": kwargs, "field": field}
            for i, (name, args, kwargs, field) in enumerate(calls)]


# Specs whose proportions the thesis's Case 1 start cannot hold: refused, naming the
# field, with --start thesis; planned (or reported as having no working strategy,
# exit 3) from the planner's own start.
THESIS_START_CASES = ("spatial_L_too_long", "spatial_tiny_peg", "spatial_tiny_peg_short_L",
                      "spatial_long_peg", "spatial_l_below_w")


def main() -> None:
    SPECS.mkdir(exist_ok=True)
    for p in SPECS.glob("*.yaml"):
        p.unlink()
    cases = []
    (SPECS / "planar_ok.yaml").write_text(_text(PLANAR), encoding="utf-8")
    (SPECS / "spatial_ok.yaml").write_text(_text(SPATIAL), encoding="utf-8")
    for name, text, field in field_cases() + raw_cases():
        (SPECS / f"{name}.yaml").write_text(text, encoding="utf-8")
        argv = ["plan", f"{{spec:{name}}}", "--out", "{out}", "--quiet", "--no-figures"]
        if name in THESIS_START_CASES:
            # the plausibility of the thesis's Case 1 start is checked where it is used
            cases.append({"id": f"spec_{name}_chosen_start", "argv": list(argv), "expect": "0or3",
                          "files": ["report.yaml", "report.md"]})
            argv += ["--start", "thesis"]
        case = {"id": f"spec_{name}", "argv": argv}
        if field is None:
            case.update(expect=0, files=["report.yaml", "report.md"])
        else:
            case["field"] = field
        cases.append(case)
    cases += cli_cases()
    import yaml

    (HERE / "cases.yaml").write_text(
        "# Generated by tests/corpus/generate.py: do not edit by hand.\n"
        + yaml.safe_dump(cases, sort_keys=False, width=100, allow_unicode=True), encoding="utf-8")
    api = api_cases()
    (HERE / "api_cases.yaml").write_text(
        "# Generated by tests/corpus/generate.py: do not edit by hand.\n"
        + yaml.safe_dump(api, sort_keys=False, width=100, allow_unicode=True), encoding="utf-8")
    print(f"{len(cases)} cases, {len(api)} API cases, {len(list(SPECS.glob('*.yaml')))} spec files")


if __name__ == "__main__":
    main()
