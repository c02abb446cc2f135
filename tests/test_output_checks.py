"""The output is checked before a run starts (issue 14, 4), and Ctrl-C acts promptly on the
compiled path too, also with a large output interval (issue 14, 12)."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest
import yaml

from fmrac_cosim.cli import main

HERE = Path(__file__).resolve().parent

CONFIG = """
name: lp
stop_time: 1.0
step_size: 0.01
output_interval: 0.01
components:
  lp: {type: "user_kernels:LowPass", parameters: {tau: 0.5, u: 1.0}}
"""


def write(folder: Path, text: str = CONFIG) -> Path:
    path = folder / "lp.yaml"
    path.write_text(textwrap.dedent(text))
    return path


def run_cli(args: list[str], capsys: pytest.CaptureFixture[str]) -> tuple[int, str]:
    code = main(args)
    return code, capsys.readouterr().err.strip()


@pytest.fixture(autouse=True)
def user_modules(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.syspath_prepend(str(HERE))


def test_output_that_is_a_file_is_refused_before_the_run(tmp_path, capsys) -> None:
    target = tmp_path / "out"
    target.write_text("not a folder")
    code, err = run_cli(["run", str(write(tmp_path)), "-o", str(target)], capsys)
    assert code == 2 and len(err.splitlines()) == 1
    assert err == f"error: {target}: -o: is a file, expected a folder for the results"
    assert target.read_text() == "not a folder"


@pytest.mark.parametrize("suffix", [".csv", ".meta.yaml"])
def test_a_result_path_that_is_a_folder_is_refused(tmp_path, capsys, suffix: str) -> None:
    out = tmp_path / "out"
    (out / f"lp{suffix}").mkdir(parents=True)
    code, err = run_cli(["run", str(write(tmp_path)), "-o", str(out)], capsys)
    assert code == 2 and len(err.splitlines()) == 1
    assert err == f"error: {out / f'lp{suffix}'}: -o: is a folder, expected a file the run writes"
    assert sorted(p.name for p in out.iterdir()) == [f"lp{suffix}"]  # nothing else written


def test_an_output_folder_that_cannot_be_created_is_refused(tmp_path, capsys) -> None:
    blocker = tmp_path / "file"
    blocker.write_text("x")
    code, err = run_cli(["run", str(write(tmp_path)), "-o", str(blocker / "sub")], capsys)
    assert code == 2 and len(err.splitlines()) == 1
    assert err.startswith(f"error: {blocker / 'sub'}: -o: cannot create the folder (")


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes into read-only folders")
def test_a_read_only_output_folder_is_refused(tmp_path, capsys) -> None:
    out = tmp_path / "ro"
    out.mkdir()
    out.chmod(0o500)
    try:
        code, err = run_cli(["run", str(write(tmp_path)), "-o", str(out)], capsys)
    finally:
        out.chmod(0o700)
    assert code == 2 and err.startswith(f"error: {out}: -o: cannot write into the folder")


def test_ctrl_c_acts_within_a_second_on_the_compiled_path(tmp_path) -> None:
    """One row per 1e5 s of a 1e9-step run: the compiled loop must still look up often."""
    long = CONFIG.replace("stop_time: 1.0", "stop_time: 1.0e7").replace(
        "output_interval: 0.01", "output_interval: 1.0e5"
    )
    env = dict(os.environ, PYTHONPATH=str(HERE))
    out = tmp_path / "out"
    command = [sys.executable, "-m", "fmrac_cosim", "run", str(write(tmp_path, long))]
    proc = subprocess.Popen([*command, "-o", str(out), "--path", "fast"], env=env)
    meta = out / "lp.meta.yaml"
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline and not (meta.exists() and "running" in meta.read_text()):
        time.sleep(0.05)
    time.sleep(0.5)
    sent = time.monotonic()
    proc.send_signal(signal.SIGINT)
    proc.wait(timeout=30)
    took = time.monotonic() - sent
    assert proc.returncode == 1
    doc = yaml.safe_load(meta.read_text())
    assert doc["status"] == "interrupted" and doc["steps_done"] < 1e9
    assert took < 1.5, f"took {took:.2f} s to stop"


@pytest.mark.parametrize("path", ["generic", "fast"])
def test_column_names_a_csv_header_cannot_hold_are_made_safe(tmp_path, path: str) -> None:
    """fmpy's read_csv splits the header at every comma: unsafe characters are replaced, the
    names made unique, and the metadata maps each CSV column back to its variable."""
    from fmpy.util import read_csv

    from fmrac_cosim.config.loader import load_config
    from fmrac_cosim.runner import run_config

    cfg = write(tmp_path, CONFIG.replace('LowPass", parameters: {tau: 0.5, u: 1.0}', 'LowPass"') +
                "  odd: {type: \"user_slaves:OddNames\"}\n")  # fmt: skip
    report = run_config(load_config(cfg), tmp_path / path, progress=False, path=path)
    assert report.outcome.ok and report.path == path
    data = read_csv(str(report.csv))
    expected = ["time", "lp.y", "odd.q[1;1]", "odd.say 'hi'", "odd.two lines", "odd.q[1;1]#2"]
    assert list(data.dtype.names) == expected
    # the last row holds what the step from t = 0.99 returned: 2 + 0.99 and 4 + 0.99, unshifted
    assert data["odd.say 'hi'"][-1] == pytest.approx(2.99)
    assert data["odd.q[1;1]#2"][-1] == pytest.approx(4.99)
    meta = yaml.safe_load(Path(report.metadata).read_text())
    assert meta["csv_columns"] == {
        "odd.q[1;1]": "odd.q[1,1]", "odd.say 'hi'": 'odd.say "hi"',
        "odd.two lines": "odd.two\nlines", "odd.q[1;1]#2": "odd.q[1;1]",
    }  # fmt: skip
    assert report.result['odd.say "hi"'][-1] == pytest.approx(2.99)  # in memory: the real names


@pytest.fixture
def small_disk(tmp_path: Path):
    """A 256 KiB tmpfs (needs root and a kernel that lets us mount), unmounted afterwards."""
    folder = tmp_path / "small"
    folder.mkdir()
    mounted = subprocess.run(
        ["mount", "-t", "tmpfs", "-o", "size=256k", "tmpfs", str(folder)], capture_output=True
    )
    if mounted.returncode != 0:
        pytest.skip(f"cannot mount a small tmpfs here: {mounted.stderr.decode().strip()}")
    yield folder
    subprocess.run(["umount", "-l", str(folder)], check=False)


@pytest.mark.parametrize("path", ["generic", "fast"])
def test_a_full_disk_ends_the_run_with_whole_rows_and_says_where(small_disk, path, capsys):
    """The CSV fills the disk mid-run: one line, exit 1, the CSV cut at its last whole row,
    and the metadata (or the message, if even it cannot be written) says why."""
    long = CONFIG.replace("stop_time: 1.0", "stop_time: 100.0").replace(
        "output_interval: 0.01", "output_interval: 0.01"
    ).replace("step_size: 0.01", "step_size: 0.001")  # fmt: skip
    cfg = write(small_disk.parent, long)
    code, err = run_cli(["run", str(cfg), "-o", str(small_disk), "--path", path], capsys)
    assert code == 1 and len(err.splitlines()) == 1, err
    assert "cannot write" in err and "No space left on device" in err
    text = (small_disk / "lp.csv").read_text()
    assert text.endswith("\n")
    rows = text.splitlines()[1:]
    assert rows and all(line.count(",") == 1 for line in rows)  # whole rows only
    last = float(rows[-1].split(",")[0])
    assert f"rows up to t = {last:.9g} s" in err
    meta = small_disk / "lp.meta.yaml"
    if "metadata" in err:  # the disk had no room for the final sidecar either
        assert "could not be written" in err
    else:
        doc = yaml.safe_load(meta.read_text())
        assert doc["status"] == "failed" and "No space left" in doc["message"]


def test_a_second_run_into_the_same_output_refuses_while_the_first_writes(tmp_path, capsys):
    long = CONFIG.replace("stop_time: 1.0", "stop_time: 1.0e7").replace(
        "output_interval: 0.01", "output_interval: 1.0e5"
    )
    cfg = write(tmp_path, long)
    out = tmp_path / "out"
    env = dict(os.environ, PYTHONPATH=str(HERE))
    command = [sys.executable, "-m", "fmrac_cosim", "run", str(cfg), "-o", str(out)]
    first = subprocess.Popen([*command, "--path", "fast"], env=env)
    meta = out / "lp.meta.yaml"
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline and not (meta.exists() and "running" in meta.read_text()):
        time.sleep(0.05)
    before = (out / "lp.csv").read_bytes()
    try:
        code, err = run_cli(["run", str(cfg), "-o", str(out), "--set", "stop_time=1"], capsys)
    finally:
        first.send_signal(signal.SIGINT)
        first.wait(timeout=30)
    assert code == 2 and len(err.splitlines()) == 1
    assert err.startswith(f"error: {out / 'lp.csv'}: -o: is being written by another run")
    assert (out / "lp.csv").read_bytes()[: len(before)] == before  # the first run's rows stand
    assert yaml.safe_load(meta.read_text())["status"] == "interrupted"  # its own metadata
    assert main(["run", str(cfg), "-o", str(out), "--set", "stop_time=1"]) == 0  # free again


def test_an_unknown_recorded_variable_names_its_entry(tmp_path, capsys) -> None:
    text = CONFIG + "output:\n  variables: [lp.y, lp.nope]\n"
    code, err = run_cli(["validate", str(write(tmp_path, text))], capsys)
    assert code == 2
    assert err.endswith("lp.yaml: output.variables[1]: 'lp' has no variable 'nope'")
