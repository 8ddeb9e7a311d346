"""Faults in real campaigns (YADE runs): a diverging run is stopped at the watchdog's next check and
reported with its job while the other jobs finish; `extrudem compare` killed with SIGKILL mid-run resumes
on the rerun, keeping what had finished and running nothing twice; a second `compare` on the same --out is
refused naming the lock."""
import os
import re
import signal
import subprocess
import time

from extrudem.runs import campaign
from extrudem import runtime
from extrudem.model import scene

SCRIPT = runtime.ROOT / "tests" / "scripts" / "diverge.py"


def _job(tmp_path, name, factor):
    out = tmp_path / name
    return campaign.Job(name, str(SCRIPT), [], str(out), "r.json",
                        argv=runtime.yade_command("-n", "-x", SCRIPT, out, factor))


def test_a_diverging_run_is_stopped_at_the_next_check_and_the_campaign_goes_on(tmp_path):
    # 30 x the stable step diverges within a few steps; 0.5 x is the stable step itself with margin
    outcomes = campaign.run([_job(tmp_path, "diverges", 30.0), _job(tmp_path, "stable", 0.5)], workers=1,
                            progress=None)
    bad, good = outcomes
    assert bad.status == "failed" and good.status == "done"
    assert bad.message.startswith("diverges: exit 1, no r.json")
    log = (tmp_path / "diverges" / "log.txt").read_text()
    first = int(re.search(r"first non-physical step (\d+)", log).group(1))
    stopped = int(re.search(r"diverge: the run blew up at t=\S+ s, step (\d+) \(rms speed", log).group(1))
    assert first <= stopped <= first + scene.CHECK_STEPS  # within one check interval
    assert "the run blew up" in bad.message  # the job's own words reach the campaign's report


def _compare(dataset, out):
    return subprocess.Popen([str(runtime.ROOT / "bin" / "extrudem"), "compare", "--data", str(dataset), "--preset",
                             "test", "--out", str(out), "--extra-nozzles", "none", "--workers", "1"],
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)


def _processes_on(folder):
    found = []
    for pid in filter(str.isdigit, os.listdir("/proc")):
        try:
            if str(folder).encode() in open(f"/proc/{pid}/cmdline", "rb").read():
                found.append(int(pid))
        except OSError:
            pass
    return found


def test_compare_killed_mid_run_resumes_and_repeats_nothing(tmp_path, m3_dataset):
    out = tmp_path / "out"
    first = _compare(m3_dataset, out)
    deadline = time.time() + 300
    while not list(out.glob("runs/*/base/extrude-M3-D35/log.txt")):
        assert first.poll() is None and time.time() < deadline, first.stdout.read()
        time.sleep(0.2)
    calibration = next(out.glob("runs/*/calibration-M3/calibration.json"))
    stamp = calibration.stat().st_mtime_ns

    second = _compare(m3_dataset, out)  # the same --out while the first runs
    said = second.communicate(timeout=120)[0]
    assert second.returncode == 2, said
    assert f"in use by 'extrudem compare' (pid {first.pid}) (lock {out}/.extrudem.lock)" in said

    first.send_signal(signal.SIGKILL)
    first.wait()
    time.sleep(1.0)
    assert not _processes_on(out)  # the extrusion died with its campaign
    assert not list(out.glob("runs/*/base/extrude-M3-D35/extrusion.json"))
    assert not list(out.rglob("*.part"))

    again = _compare(m3_dataset, out)
    said = again.communicate(timeout=600)[0]
    assert again.returncode == 0, said
    assert "[campaign] calibrate M3: skipped" in said and "[campaign] extrude M3 D35 base: done" in said
    assert calibration.stat().st_mtime_ns == stamp  # finished before the kill: kept, not rerun
    assert (out / "report.html").is_file()

    planned = subprocess.run([str(runtime.ROOT / "bin" / "extrudem"), "compare", "--data", str(m3_dataset), "--preset",
                              "test", "--out", str(out), "--extra-nozzles", "none", "--dry-run"],
                             capture_output=True, text=True, timeout=120).stdout
    assert "extrudem compare --dry-run: 2 runs, 2 done, 0 to run" in planned


def test_compare_over_packings_plans_every_seed_and_refuses_a_bad_list(m3_dataset, tmp_path):
    from extrudem import runtime
    command = [str(runtime.ROOT / "bin" / "extrudem"), "compare", "--data", str(m3_dataset), "--preset", "test",
               "--out", str(tmp_path / "out"), "--extra-nozzles", "none", "--dry-run"]
    planned = subprocess.run(command + ["--seeds", "1-3"], capture_output=True, text=True, timeout=120)
    assert planned.returncode == 0, planned.stdout + planned.stderr
    assert "extrudem compare --dry-run: 6 runs, 0 done, 6 to run" in planned.stdout  # a calibration, an extrusion
    for seed in (1, 2, 3):  # each job's name carries its packing, "(test-seed<N>-<inputs>)"
        assert planned.stdout.count(f"(test-seed{seed}-") == 2, planned.stdout
    for bad in ("1", "2,2", "0-2", "a,b"):
        refused = subprocess.run(command + ["--seeds", bad], capture_output=True, text=True, timeout=120)
        assert refused.returncode == 2 and f"--seeds={bad!r}" in refused.stderr, (bad, refused.stderr)
    assert not (tmp_path / "out").exists()
