"""The ``extrudem`` command.

Every subcommand that needs YADE first runs ``tools/setup``, which installs what is
missing, reuses the machine's cached YADE build and rebuilds our plugin if its sources
changed; so a fresh clone needs nothing else.
"""
import argparse
import json
import os
import sys
from pathlib import Path

from extrudem import presets, runtime


def _exec(argv, env):
    sys.stdout.flush()
    sys.stderr.flush()
    os.execve(argv[0], argv, env)


def cmd_setup(args):
    runtime.run_setup()
    print(f"ready: {runtime.ENV_FILE}")


def cmd_yade(args):
    runtime.run_setup(quiet=True)
    _exec(runtime.yade_command(*args.yade_args), runtime.yade_environment())


def cmd_demo(args):
    runtime.run_setup(quiet=True)
    script = runtime.ROOT / "scenarios" / "settle_box.py"
    argv = runtime.yade_command("-n", "-x", script, "--out", args.out, "--particles", args.particles)
    _exec(argv, runtime.yade_environment())


def cmd_slump(args):
    """The paper's order (Sec. 3.3.1): calibrate F_max,comp on this mix, preset and packing seed into
    OUT/calibration (skipped when it is there), then the slump test with that factor; ``--comp-factor``
    takes a factor instead (1: the von Mises starting value)."""
    import subprocess
    from pathlib import Path

    from extrudem.experiments import slump
    from extrudem.results import read_json
    from extrudem.model.scene import check_comp_factor
    if args.comp_factor is not None:
        check_comp_factor(args.comp_factor, "--comp-factor")
    if args.scale is not None:
        slump.preset(args.preset, args.scale)  # refused before anything runs
    runtime.run_setup(quiet=True)
    env = runtime.yade_environment()
    common = ["--mix", args.mix, "--preset", args.preset, "--seed", args.seed, "--scale", args.scale or 0.0]
    factor = args.comp_factor
    if factor is None:
        calibration = Path(args.out) / "calibration"
        done = subprocess.run(runtime.yade_command("-n", "-x", runtime.ROOT / "scenarios" / "calibrate.py", *common,
                                                   "--out", calibration), env=env)
        if done.returncode:
            sys.exit(done.returncode)
        factor = read_json(calibration / "calibration.json")["comp_factor"]
        print(f"slump: calibrated F_max,comp factor {factor:.4g} ({calibration}/calibration.json)", flush=True)
    argv = runtime.yade_command("-n", "-x", runtime.ROOT / "scenarios" / "slump.py", *common, "--out", args.out,
                                "--vtk", int(args.vtk), "--comp-factor", repr(float(factor)))
    _exec(argv, env)


def cmd_extrude(args):
    from extrudem.experiments import extrusion
    from extrudem.model.scene import check_comp_factor
    from extrudem.experiments.calibration import FACTOR_SCALE_EXPONENT, check_scale, factor_at_scale
    check_comp_factor(args.comp_factor, "--comp-factor")
    check_scale("--calibrated-at", args.calibrated_at)
    # the extrusion's particles are real-size at every preset: a factor from a coarse-grained cone is carried to them
    factor = factor_at_scale(args.comp_factor, args.calibrated_at, extrusion.EXPERIMENT.particle_scale(args.preset))
    if factor != args.comp_factor:
        print(f"extrude: --comp-factor {args.comp_factor:g} calibrated at s = {args.calibrated_at:g}, carried to the "
              f"extrusion's particles: {factor:.4g} (k (s_cal / s)^{FACTOR_SCALE_EXPONENT:g})", flush=True)
    # refused before anything runs
    extrusion.settings_for(args.preset, args.piston_speed, args.conveyor_speed, args.barrel_height, args.duration)
    extrusion.check_nozzle_spheres(args.nozzle_spheres, args.nozzle * 1e-3)
    extrusion.check_core_ratio(args.core_ratio)
    runtime.run_setup(quiet=True)
    script = runtime.ROOT / "scenarios" / "extrude.py"
    argv = runtime.yade_command("-n", "-x", script, "--mix", args.mix, "--nozzle", args.nozzle, "--preset", args.preset,
                                "--seed", args.seed, "--out", args.out, "--vtk", int(args.vtk),
                                "--piston-speed", args.piston_speed, "--conveyor-speed", args.conveyor_speed,
                                "--comp-factor", repr(float(factor)), "--barrel-height", args.barrel_height,
                                "--duration", args.duration, "--nozzle-spheres", args.nozzle_spheres,
                                "--core-ratio", args.core_ratio)
    _exec(argv, runtime.yade_environment())


def _effects(items):
    """The --effect options as a specification, checked against the plugin's classes (a short YADE subprocess:
    this process does not import yade) before anything runs; returns (spec, catalogue)."""
    from extrudem.model import effects
    text = ",".join(items)
    known = effects.catalogue_via_yade(text)
    return effects.parse(text, known), known


def cmd_compare(args):
    from extrudem.evidence import data
    from extrudem.runs import pipeline, study
    from extrudem.validate import ParameterError
    try:
        pipeline.load(args.data)  # a malformed dataset stops here, before anything is written or set up
        runtime.run_setup(quiet=True)
        extra = () if args.extra_nozzles.strip() in ("", "none") else tuple(
            int(x) for x in args.extra_nozzles.split(","))
        model = study.Model(args.preset, args.seed, _effects(args.effect)[0], nozzles=extra,
                            nozzle_spheres=args.nozzle_spheres)
        seeds = _seeds(args.seeds) if args.seeds else None
        outcome = pipeline.compare(args.data, model, args.out, workers=args.workers, ledger_path=args.ledger,
                                   runs=args.runs, scheduler=args.scheduler, dry_run=args.dry_run, seeds=seeds)
    except (data.DataError, ParameterError) as e:
        print(f"extrudem compare: {e}", file=sys.stderr)
        return 2
    if args.dry_run:
        return _print_plan("compare", outcome, args)
    table, page = outcome
    done = table.dropna(subset=["residual"])
    over = f", the mean over {len(seeds)} packings" if seeds else ""
    print(f"{int(done.fails.sum())} of {len(done)} observations fail beyond their measurement uncertainty{over} "
          f"(a ledger beside a diagnosis counts the packing scatter too); report: {page}")
    return 0


def _seeds(text):
    """Packing seeds from "1,2,3" or "1-3": distinct integers >= 1, at least two."""
    from extrudem.validate import ParameterError
    seeds = []
    try:
        for part in text.split(","):
            low, _, high = part.strip().partition("-")
            seeds += list(range(int(low), int(high or low) + 1))
    except ValueError:
        raise ParameterError(f"--seeds={text!r}: must be packing seeds such as 1,2,3 or 1-3") from None
    if len(seeds) < 2 or min(seeds) < 1 or len(set(seeds)) != len(seeds):
        raise ParameterError(f"--seeds={text!r}: must be at least two distinct packing seeds >= 1, such as 1,2,3")
    return seeds


def cmd_synth(args):
    from extrudem.evidence import data
    from extrudem.diagnosis import synth
    from extrudem.validate import ParameterError
    if args.like:
        try:
            synth.design_like(args.like)  # a malformed dataset stops here, before anything is set up
        except (data.DataError, ParameterError) as e:
            print(f"extrudem synth: {e}", file=sys.stderr)
            return 2
    runtime.run_setup(quiet=True)
    try:
        spec = _effects(args.effect)[0]
        noise = args.noise if args.noise is not None or args.like else 0.03
        outcome = synth.synth_many([(spec, args.out, args.key)], noise, args.seed, preset=args.preset,
                                   workers=args.workers, scheduler=args.scheduler, dry_run=args.dry_run, like=args.like)
    except (data.DataError, ParameterError) as e:
        print(f"extrudem synth: {e}", file=sys.stderr)
        return 2
    if args.dry_run:
        return _print_plan("synth", outcome, args)
    out, key = outcome[0]
    print(f"dataset: {out}\nanswer key (keep it apart): {key}")
    return 0


def _at_least(low):
    def parse(text):
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r}: must be an integer >= {low}") from None
        if value < low:
            raise argparse.ArgumentTypeError(f"{value}: must be an integer >= {low}")
        return value
    return parse


def cmd_diagnose(args):
    from extrudem.evidence import data
    from extrudem.diagnosis import diagnose
    from extrudem.runs import pipeline
    from extrudem.validate import ParameterError
    try:
        pipeline.load(args.data)  # a malformed dataset stops here, before anything is written or set up
        runtime.run_setup(quiet=True)
        s = diagnose.diagnose(args.data, args.preset, args.out,
                              seeds=range(1, args.packings + 1) if args.packings else None,
                              probe_seeds=tuple(range(1, args.probe_packings + 1)), probe_points=args.probe_points,
                              refine=args.refine, workers=args.workers, scheduler=args.scheduler, dry_run=args.dry_run,
                              catalogue=_effects([])[1],
                              intervals=args.interval_calibration)
    except (data.DataError, ParameterError) as e:
        print(f"extrudem diagnose: {e}", file=sys.stderr)
        return 2
    if args.dry_run:
        return _print_plan("diagnose", s, args, then="then more base packings if the data's uncertainty asks for them, "
                                                      f"up to {args.refine} round(s) of probes where the data point "
                                                      "(--refine), and the comparison rerun with the winner")
    print(s["verdict"])
    print("  what these data can show (the weakest strength claimed): " + "; ".join(f["text"] for f in s["reach"]))
    for v in s["versions"]:
        print(f"  {v['version']}: reduced chi2 {v['reduced_chi2']:.2f}, mean relative error "
              f"{v['mean_relative_error']:.1%}, {v['failing']} failing")
    command = diagnose.next_command(s, args.data, args.preset, args.out, best=True)
    if command:
        why = "to use it from now on (" if s["claimed"] else "to try the best candidate anyway (not claimed; "
        print(f"{why}its version joins the ledger): {command}")
    print(f"report: {args.out}/diagnosis.html ({s['seconds']:.0f} s)")
    return 0


def cmd_calibrate_intervals(args):
    from extrudem.diagnosis import calibrate_intervals as ci, synth
    from extrudem.evidence import data
    from extrudem.validate import ParameterError
    settings = {"seeds": range(1, args.packings + 1) if args.packings else None,
                "probe_seeds": tuple(range(1, args.probe_packings + 1)), "probe_points": args.probe_points,
                "refine": args.refine}
    try:
        synth.design_like(args.data)  # a malformed dataset stops here, before anything is written or set up
        runtime.run_setup(quiet=True)
        c = ci.calibrate_intervals(args.data, args.preset, args.out, datasets=args.datasets,
                                   first_seed=args.first_seed, noise=args.noise, runs=args.runs,
                                   catalogue=_effects([])[1], workers=args.workers, scheduler=args.scheduler,
                                   dry_run=args.dry_run, judge=args.judge, **settings)
    except (data.DataError, ParameterError) as e:
        print(f"extrudem calibrate-intervals: {e}", file=sys.stderr)
        return 2
    if args.dry_run:
        return _print_plan("calibrate-intervals", c, args,
                           then=f"then {args.datasets} diagnoses (their base and probe runs shared, as one "
                                "diagnosis's, with --runs a diagnosis's folder)")
    held = lambda scores: sum(s <= 1 for s in scores)  # noqa: E731
    print(f"{c.datasets} hidden datasets like {args.data}: the likelihood's own 68 / 95 % intervals held the truth "
          f"in {held(c.scores68)} / {held(c.scores95)}; factors on the deviance rise {c.q68:.3g} (68 %) and "
          f"{c.q95:.3g} (95 %)")
    if args.judge:  # as calibrate_intervals judged and wrote it
        j = json.loads((Path(args.out) / "calibration-datasets.json").read_text())["judgement"]
        print(f"{args.judge} judged on them: its 68 % intervals held the truth in {j['held68']} of {j['datasets']}, "
              f"its 95 % ones in {j['held95']} (intervals that hold as often as they say: {j['range68'][0]}-"
              f"{j['range68'][1]} and {j['range95'][0]}-{j['range95'][1]}, binomial 95 % ranges)")
    print("to use it: ./bin/extrudem diagnose --data " + str(args.data) + f" --preset {args.preset} "
          f"--interval-calibration {Path(args.out) / 'interval-calibration.json'}"
          + ("" if args.runs is None else f" --out {args.runs}"))
    return 0


def _print_plan(command, rows, args, then=""):
    """--dry-run: the jobs, which are done, and the time left from the preset's estimates."""
    from extrudem.experiments import REGISTRY
    from extrudem.runs.study import CALIBRATION_ESTIMATE_S
    estimates = {"calibration": CALIBRATION_ESTIMATE_S[args.preset]} | {
        name: e.estimate_s[args.preset] for name, e in REGISTRY.items()}
    rerun, version = os.environ.get("EXTRUDEM_RERUN_STALE") == "1", runtime.code_version()
    rows = [(j, ("to run: other code" if rerun else "done by other code") if state == "done" and j.stale(version)
             else state) for j, state in rows]
    todo = [j for j, state in rows if not state.startswith("done")]
    minutes = sum(j.estimate for j in todo) / 60
    wall = "on the Dask cluster's workers" if args.scheduler else f"about {minutes / args.workers:.1f} min with " \
                                                                  f"{args.workers} at once"
    print(f"extrudem {command} --dry-run: {len(rows)} runs, {len(rows) - len(todo)} done, {len(todo)} to run; "
          f"{minutes:.1f} min of runs at one thread, {wall} (the `{args.preset}` estimates: "
          f"{estimates} s)" + (f"; {then}" if then else ""))
    for job, state in rows:
        print(f"  {state:<22} {job.name:<40} ~{job.estimate:.0f} s  {job.out}")
    return 0


def _test_processes(pytest_args):
    """With EXTRUDEM_TEST_PARALLEL=1, pytest-xdist's options that run the suite on every core, a test module per
    process (its module-scoped runs stay in one process), unless the caller chose (-n, -p no:xdist) or xdist is
    missing. Off by default until the failure of session 14's fresh-clone xdist run is found."""
    if os.environ.get("EXTRUDEM_TEST_PARALLEL") != "1":
        return []
    if any(a == "-n" or a.startswith(("-n", "--numprocesses", "--dist")) or a == "no:xdist" for a in pytest_args):
        return []
    import importlib.util
    if importlib.util.find_spec("xdist") is None:  # Debian's python3-pytest-xdist
        print("extrudem test: pytest-xdist is missing (Debian's python3-pytest-xdist): the tests run one at a time",
              file=sys.stderr)
        return []
    return ["-n", "auto", "--dist", "loadfile"]


def _test_targets(pytest_args):
    """The suite's folder, unless the arguments name test files or node ids of their own (tests/test_x.py,
    tests/test_x.py::test_y, relative to the checkout): then only those."""
    named = any(not a.startswith("-") and (runtime.ROOT / a.split("::")[0]).exists() for a in pytest_args)
    return [] if named else [str(runtime.ROOT / "tests")]


def cmd_status(args):
    from extrudem.runs import status
    for folder in args.folders:
        print(status.describe(folder))


def cmd_test(args):
    runtime.run_setup()
    durations = [] if any(a.startswith("--durations") for a in args.pytest_args) else ["--durations=20"]  # the suite's cost, in every CI log
    argv = [runtime.PYTHON, "-m", "pytest", *_test_targets(args.pytest_args), *_test_processes(args.pytest_args),
            *durations, *args.pytest_args]
    env = runtime.yade_environment()
    env["PYTHONDONTWRITEBYTECODE"] = "1"
    os.chdir(runtime.ROOT)
    _exec(argv, env)


def _campaign_options(s):
    s.add_argument("--scheduler", default=os.environ.get("EXTRUDEM_SCHEDULER") or None, metavar="ADDRESS",
                   help="run on the Dask cluster of this scheduler, e.g. tcp://head:8786 (default: $EXTRUDEM_SCHEDULER; "
                        "none: --workers local processes). See docs/cluster.md")
    s.add_argument("--dry-run", action="store_true", help="list the runs it would make, which are done, and their "
                                                          "estimated time; run nothing")
    s.add_argument("--rerun-stale", action="store_true",
                   help="run again the finished runs that other code made (the plugin's, Python's or the scenarios' "
                        "sources changed since); by default they are reused and counted (also $EXTRUDEM_RERUN_STALE=1)")


def _preset(s, default="quick"):
    s.add_argument("--preset", default=default, choices=presets.NAMES,
                   help="resolution: test (coarse, for pytest), quick (minutes per run) or paper (the paper's sizes, "
                        "hours) (default: %(default)s; what each means per test: docs/scenarios.md)")


def _mix(s):
    import csv
    with open(runtime.ROOT / "data" / "paper" / "mixes.csv", newline="", encoding="utf-8-sig") as f:
        names = [row["mix"].strip() for row in csv.DictReader(f)]  # the names only: the mixes load when a run needs them
    s.add_argument("--mix", default="M1", choices=names, help="the paper's mix (default: %(default)s)")


def _nozzle_spheres(s):
    s.add_argument("--nozzle-spheres", type=float, default=0.0, metavar="D",
                   help="[m] the nozzle's cone made of fixed spheres of diameter D, a rough wall, as the paper's "
                        "nozzle is made of spheres (our reading of their size: 0.00236); 0, facets, a smooth wall "
                        "(default: %(default)s)")


def build_parser():
    p = argparse.ArgumentParser(
        prog="extrudem",
        description="Two-phase (hard-core/soft-shell) DEM of fresh 3D-printable concrete, "
                    "as a YADE 2025.2.0 plugin.")
    sub = p.add_subparsers(dest="command", required=True, metavar="COMMAND")

    s = sub.add_parser("setup", help="install missing Debian packages, build YADE (cached) and our plugin")
    s.set_defaults(func=cmd_setup)

    s = sub.add_parser("yade", help="run YADE with the extrudem plugin (arguments as for yade)",
                       prefix_chars="\0")
    s.add_argument("yade_args", nargs=argparse.REMAINDER)
    s.set_defaults(func=cmd_yade)

    s = sub.add_parser("demo", help="settle a small box of concrete particles and write the result")
    s.add_argument("--out", default="results/demo", help="result folder (default: %(default)s)")
    s.add_argument("--particles", type=int, default=400, help="number of particles (default: %(default)s)")
    s.set_defaults(func=cmd_demo)

    s = sub.add_parser("slump", help="the slump test (ASTM C143 cone) for a mix; writes slump.json in --out")
    _mix(s)
    _preset(s)
    s.add_argument("--seed", type=int, default=1)
    s.add_argument("--out", default="results/slump", help="result folder (default: %(default)s)")
    s.add_argument("--vtk", action="store_true", help="write VTK files for ParaView")
    s.add_argument("--comp-factor", type=float, default=None,
                   help="F_max,comp as a multiple of the von Mises starting value, in (0, 1000] "
                        "(default: calibrate it first, the paper's Sec. 3.3.1)")
    s.add_argument("--scale", type=float, default=None,
                   help="coarse-graining factor instead of the preset's, 1 (real sizes) to 6, the preset's other "
                        "settings kept: a resolution study (bench/resolution.py)")
    s.set_defaults(func=cmd_slump)

    s = sub.add_parser("extrude", help="piston extrusion through a nozzle; writes extrusion.json and force.csv in --out")
    _mix(s)
    s.add_argument("--nozzle", type=int, default=20, help="outlet diameter [mm]: 15, 20, 25, 30, 35 (default: %(default)s)")
    _preset(s)
    s.add_argument("--piston-speed", type=float, default=presets.PISTON_SPEED,
                   help="[m/s] (paper's simulation: %(default)s)")
    s.add_argument("--conveyor-speed", type=float, default=presets.CONVEYOR_SPEED,
                   help="[m/s] (paper's simulation: %(default)s)")
    s.add_argument("--comp-factor", type=float, default=1.0,
                   help="F_max,comp as a multiple of the von Mises starting value, in (0, 1000] (default: %(default)s; "
                        "`extrudem slump` and scenarios/calibrate.py write the calibrated one)")
    s.add_argument("--calibrated-at", type=float, default=1.0,
                   help="the coarse-graining factor s of the cone --comp-factor was calibrated on, in (0, 10] (its "
                        "calibration.json's `scale`: 4 at test, 3 at quick); the factor is carried to the extrusion's "
                        "real-size particles as k s^0.46 (default: %(default)s, a factor for real sizes)")
    s.add_argument("--barrel-height", type=float, default=0.0,
                   help="[m] the column instead of the preset's, up to the paper's 0.3 (default: the preset's)")
    s.add_argument("--duration", type=float, default=0.0,
                   help="[s] the stroke's time instead of the preset's; piston speed x duration within 90 %% of the "
                        "barrel (default: the preset's)")
    _nozzle_spheres(s)
    s.add_argument("--core-ratio", type=float, default=0.0, metavar="R",
                   help="the core's normal stiffness R times the elastic shell's, in [1, 1e5] (default: the model's 10); "
                        "the time step shortens as 1 / sqrt(R)")
    s.add_argument("--seed", type=int, default=1)
    s.add_argument("--out", default="results/extrude", help="result folder (default: %(default)s)")
    s.add_argument("--vtk", action="store_true", help="write VTK files for ParaView")
    s.set_defaults(func=cmd_extrude)

    s = sub.add_parser("compare", help="run what a dataset needs, compare, write an HTML report (the main job)")
    s.add_argument("--data", default=str(runtime.ROOT / "data" / "paper"),
                   help="dataset folder: observations.csv, mixes.csv (default: the paper's, %(default)s)")
    _preset(s)
    s.add_argument("--seed", type=int, default=1, help="packing seed (default: %(default)s)")
    s.add_argument("--seeds", default=None, metavar="LIST",
                   help="several packings, e.g. 1,2,3 or 1-3: the mean over them is compared, with their scatter "
                        "(replaces --seed)")
    s.add_argument("--effect", action="append", default=[], metavar="NAME=VALUE",
                   help="switch an effect on (repeatable; NAME.attribute=VALUE for another attribute)")
    _nozzle_spheres(s)
    s.add_argument("--workers", type=int, default=2, help="simultaneous runs (default: %(default)s, the cores)")
    _campaign_options(s)
    s.add_argument("--out", default="results/compare", help="report folder (default: %(default)s)")
    s.add_argument("--extra-nozzles", default="15,20,25,30,35", metavar="LIST",
                   help="outlet diameters [mm] extruded for every mix besides the dataset's own (default: %(default)s, "
                        "the paper's five; 'none': only the dataset's)")
    s.add_argument("--runs", default=None, metavar="DIR",
                   help="folder holding the runs (default: --out), e.g. a diagnosis's, whose runs are then reused")
    s.add_argument("--ledger", default=None, metavar="FILE",
                   help="add this model version and its errors to a ledger CSV (e.g. the one diagnose wrote)")
    s.set_defaults(func=cmd_compare)

    s = sub.add_parser("synth", help="a measurement dataset made by the model with hidden effects and noise")
    s.add_argument("--effect", action="append", default=[], metavar="NAME=VALUE",
                   help="an effect to hide in the data (repeatable; none: a null dataset)")
    s.add_argument("--noise", type=float, default=None,
                   help="relative measurement noise (default: 0.03, or with --like each reading's stated uncertainty)")
    s.add_argument("--like", default=None, metavar="DIR",
                   help="a dataset folder (your measurements) whose observations, mixes and rheometer rows the "
                        "synthetic dataset takes (default: the test design on the paper's mixes)")
    s.add_argument("--seed", type=int, default=1001,
                   help="packing and noise seed (default: %(default)s, outside the packings 1-10 diagnose uses)")
    _preset(s)
    s.add_argument("--key", default=None, help="answer key file (default: <out>.answer.json beside the dataset)")
    s.add_argument("--workers", type=int, default=2, help="simultaneous runs (default: %(default)s)")
    _campaign_options(s)
    s.add_argument("--out", required=True, help="dataset folder to write")
    s.set_defaults(func=cmd_synth)

    s = sub.add_parser("diagnose", help="where the model fails, which effect is missing, the comparison rerun with it")
    s.add_argument("--data", default=str(runtime.ROOT / "data" / "paper"), help="dataset folder (default: %(default)s)")
    _preset(s)
    s.add_argument("--packings", type=_at_least(3), default=None,
                   help="base packings, seeds 1..N (default: 4, then as many as the data's uncertainty asks, at most 10)")
    s.add_argument("--probe-packings", type=_at_least(2), default=3,
                   help="packings every probe runs on, seeds 1..K (default: %(default)s)")
    s.add_argument("--probe-points", type=_at_least(2), default=4,
                   help="probes per effect across its physical range (default: %(default)s)")
    s.add_argument("--workers", type=int, default=2, help="simultaneous runs (default: %(default)s)")
    _campaign_options(s)
    s.add_argument("--refine", type=int, default=2,
                   help="rounds of probes at the fitted strengths (default: %(default)s)")
    s.add_argument("--interval-calibration", default="default", metavar="FILE",
                   help="the intervals' calibration on hidden data of this design (extrudem.diagnosis.coverage; default: the one "
                        "bundled for the preset, if the data are of its design; none: the likelihood's own)")
    s.add_argument("--out", default="results/diagnose", help="report folder (default: %(default)s)")
    s.set_defaults(func=cmd_diagnose)

    s = sub.add_parser("calibrate-intervals", help="calibrate diagnose's 68 / 95 %% intervals on hidden datasets "
                                                   "like yours (your observations, mixes and uncertainties)")
    s.add_argument("--data", default=str(runtime.ROOT / "data" / "paper"),
                   help="your dataset folder, the design to calibrate for (default: %(default)s)")
    _preset(s)
    s.add_argument("--datasets", type=_at_least(19), default=40,
                   help="hidden datasets, the catalogue's effects in turn (default: %(default)s; at least 19)")
    s.add_argument("--first-seed", type=_at_least(11), default=2001,
                   help="packing of the first hidden dataset, the next one's +1 (default: %(default)s; above "
                        "every packing a diagnosis uses)")
    s.add_argument("--noise", type=float, default=None,
                   help="relative noise of the hidden data (default: each reading's stated uncertainty)")
    s.add_argument("--packings", type=_at_least(3), default=None, help="as diagnose's")
    s.add_argument("--probe-packings", type=_at_least(2), default=3, help="as diagnose's (default: %(default)s)")
    s.add_argument("--probe-points", type=_at_least(2), default=4, help="as diagnose's (default: %(default)s)")
    s.add_argument("--refine", type=int, default=2, help="as diagnose's (default: %(default)s)")
    s.add_argument("--workers", type=int, default=2, help="simultaneous runs (default: %(default)s)")
    _campaign_options(s)
    s.add_argument("--runs", default=None, metavar="DIR",
                   help="folder holding the runs (default: --out); a diagnosis's --out shares its base and probes")
    s.add_argument("--judge", default=None, metavar="FILE",
                   help="an earlier interval-calibration.json of this design: how often its factors hold these "
                        "datasets' truths (make them on other packings: --first-seed)")
    s.add_argument("--out", default="results/interval-calibration", help="folder to write (default: %(default)s)")
    s.set_defaults(func=cmd_calibrate_intervals)

    s = sub.add_parser("status", help="where runs stand, from their folders: finished, checkpointed (how far, how "
                       "long ago) or not started; a long `paper` run's progress without YADE")
    s.add_argument("folders", nargs="+", metavar="DIR", help="a run's --out folder")
    s.set_defaults(func=cmd_status)

    s = sub.add_parser("test", help="set up, then run the test suite (pytest; YADE's own --test and --check)",
                       prefix_chars="\0")
    s.add_argument("pytest_args", nargs=argparse.REMAINDER, help="passed on to pytest")
    s.set_defaults(func=cmd_test)
    return p


def main(argv=None):
    from extrudem.runs.campaign import CampaignError
    from extrudem.results import FolderBusy
    args = build_parser().parse_args(argv)
    before = os.environ.get("EXTRUDEM_RERUN_STALE")
    if getattr(args, "rerun_stale", False):  # every campaign of this command (extrudem.runs.campaign.run) reads it
        os.environ["EXTRUDEM_RERUN_STALE"] = "1"
    try:
        return args.func(args) or 0
    except (runtime.SetupError, ValueError, FolderBusy) as e:  # bad input, set-up, a busy folder: refused, one line
        print(f"extrudem: {e}", file=sys.stderr)
        return 2
    except CampaignError as e:  # runs failed (the others finished and are kept): each job with its log's end
        print(f"extrudem {args.command}: {e}", file=sys.stderr)
        return 1
    finally:  # for this command only, not for a later call in the same process
        if before is None:
            os.environ.pop("EXTRUDEM_RERUN_STALE", None)
        else:
            os.environ["EXTRUDEM_RERUN_STALE"] = before


if __name__ == "__main__":
    sys.exit(main())
