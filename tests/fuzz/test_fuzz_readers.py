"""Each reader under coverage-guided fuzzing for a short run (``make fuzz`` runs them
long), and every input that ever broke a reader (``regressions/<reader>/``: found by
fuzzing or by review) read again."""

import os
import subprocess
import sys
from pathlib import Path

import pytest

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
from fuzz_readers import check  # noqa: E402
from seeds import READERS, seeds  # noqa: E402

#: Seconds of fuzzing per reader in the default suite (the long runs: ``make fuzz``).
SECONDS = int(os.environ.get("MESHLAB_VIS_FUZZ_SECONDS", "30"))

REGRESSIONS = sorted(p for p in (HERE / "regressions").glob("*/*") if p.is_file())


@pytest.mark.parametrize("reader", READERS)
def test_short_fuzz_run_finds_nothing(tmp_path, reader):
    command = [sys.executable, str(HERE / "fuzz_readers.py"), reader, f"-max_total_time={SECONDS}", "-timeout=10",
               "-rss_limit_mb=2048", f"-artifact_prefix={tmp_path}/", "-print_final_stats=1", str(tmp_path / "corpus")]
    # libFuzzer's memory limit reads the peak RSS, and Linux carries a forked child's peak
    # (the parent's whole size: a test worker holds gigabytes) across exec. A shell that
    # forks the fuzzer starts it from the shell's own few megabytes.
    run = subprocess.run(["/bin/sh", "-c", '"$@"; exit $?', "sh", *command],
                         capture_output=True, text=True, timeout=SECONDS + 120, cwd=tmp_path)
    found = sorted(p.name for p in tmp_path.iterdir() if p.name.startswith(("crash-", "timeout-", "oom-", "leak-")))
    assert run.returncode == 0 and not found, f"{reader}: {found}\n{run.stderr[-6000:]}"
    assert "Done" in run.stderr, run.stderr[-2000:]


@pytest.mark.parametrize("path", REGRESSIONS, ids=[f"{p.parent.name}/{p.name}" for p in REGRESSIONS])
def test_found_inputs_get_a_clean_answer(path):
    check(path.parent.name, path.read_bytes())


@pytest.mark.parametrize("reader", READERS)
def test_seeds_get_a_clean_answer(reader):
    for name, data in seeds(reader).items():
        check(reader, data)
