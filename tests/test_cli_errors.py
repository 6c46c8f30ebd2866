"""Bad input exits non-zero with one line and no traceback; --debug shows the traceback."""

from __future__ import annotations

import io
import json
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from skillchain.cli import main

from .conftest import ROOT

CLI = [sys.executable, "-m", "skillchain"]


def _run(*args: str, cwd: Path = ROOT) -> subprocess.CompletedProcess[str]:
    return subprocess.run([*CLI, *args], capture_output=True, text=True, cwd=cwd, timeout=300)


def _main(monkeypatch: pytest.MonkeyPatch, *args: str) -> subprocess.CompletedProcess[str]:
    """The CLI's entry point run in this process (for errors raised before any work: fast)."""
    err, out = io.StringIO(), io.StringIO()
    monkeypatch.setattr(sys, "argv", ["skillchain", *args])
    monkeypatch.setattr(sys, "stderr", err)
    monkeypatch.setattr(sys, "stdout", out)
    with pytest.raises(SystemExit) as exc:
        main()
    code = exc.value.code if isinstance(exc.value.code, int) else 1
    return subprocess.CompletedProcess(["skillchain", *args], code, out.getvalue(), err.getvalue())


def _one_line_error(res: subprocess.CompletedProcess[str]) -> str:
    assert res.returncode != 0
    assert "Traceback" not in res.stderr + res.stdout
    lines = [ln for ln in res.stderr.splitlines() if ln.startswith("error:")]
    assert len(lines) == 1, res.stderr
    return lines[0]


def test_unknown_skill_suggests() -> None:
    line = _one_line_error(_run("train-skill", "reahc"))
    assert "did you mean 'reach'" in line


def test_malformed_spec_names_file_line_and_key(tmp_path: Path) -> None:
    bad = tmp_path / "reach.yaml"
    bad.write_text((ROOT / "skills" / "reach.yaml").read_text().replace("max_steps:", "max_stpes:", 1))
    res = _run("eval-skill", str(bad))
    line = _one_line_error(res)
    assert res.returncode == 2
    assert f"{bad}:" in line and "max_stpes" in line and "did you mean 'max_steps'" in line


def test_debug_flag_shows_traceback() -> None:
    res = _run("--debug", "train-skill", "reahc")
    assert res.returncode != 0 and "Traceback" in res.stderr


@pytest.mark.mujoco
def test_missing_checkpoint_names_the_training_command(tmp_path: Path) -> None:
    line = _one_line_error(_run("eval-skill", "reach", "--policy", str(tmp_path / "nowhere")))
    assert "no trained policy" in line and "skillchain train-skill reach" in line


def test_resume_without_run_names_the_command(tmp_path: Path) -> None:
    line = _one_line_error(_run("train-skill", "reach", "--resume", "--run-dir", str(tmp_path)))
    assert "holds no run" in line and "skillchain train-skill reach" in line


@pytest.mark.mujoco
def test_incompatible_card_is_refused(tmp_path: Path) -> None:
    shipped = ROOT / "skills" / "library" / "reach"
    if not (shipped / "policy.zip").exists():
        pytest.skip("no shipped reach policy")
    copy = tmp_path / "policy"
    shutil.copytree(shipped, copy)
    card = json.loads((copy / "card.json").read_text())
    card["spec_hash"] = "0000000000000000"
    (copy / "card.json").write_text(json.dumps(card))
    line = _one_line_error(_run("eval-skill", "reach", "--policy", str(copy), "--episodes", "1"))
    assert "different reach spec" in line and "train-skill reach" in line


def test_reset_free_curriculum_for_another_skill_is_refused() -> None:
    res = _run("train-skill", "reach", "--curriculum", "curricula/reset_free_open.yaml", "--timesteps", "10")
    line = _one_line_error(res)
    assert res.returncode == 2 and "forward_skill is 'open', not 'reach'" in line


def test_skills_ship_refuses_an_unfinished_run(tmp_path: Path) -> None:
    line = _one_line_error(_run("skills", "ship", str(tmp_path)))
    assert "no card" in line and str(tmp_path) in line


def test_validate_checks_curricula(tmp_path: Path) -> None:
    good = _run("validate", "curricula/reset_free_open.yaml")
    assert good.returncode == 0 and "ok (curriculum reset_free)" in good.stdout
    bad = tmp_path / "rf.yaml"
    text = (ROOT / "curricula" / "reset_free_open.yaml").read_text()
    bad.write_text(text.replace("reset_oracle:", "reset_oracel:"))
    res = _run("validate", str(bad))
    line = _one_line_error(res)
    assert res.returncode == 2 and f"{bad}:" in line and "did you mean 'reset_oracle'" in line


def test_card_records_are_refused_for_what_they_would_not_measure() -> None:
    # Refused before any episode runs: a card records only the library policy's own numbers.
    line = _one_line_error(_run("eval-skill", "reach", "--policy", "oracle", "--record-held-out"))
    assert "--record-held-out needs the library policy" in line
    line = _one_line_error(_run("eval-skill", "reach", "--record-chain-start"))
    assert "--record-chain-start needs --chain-start" in line


@pytest.mark.parametrize(
    ("args", "option", "message"),
    [
        (["eval-skill", "reach", "--episodes", "0"], "--episodes", "greater than or equal to 1"),
        (["eval-skill", "reach", "--episodes", "-5"], "--episodes", "greater than or equal to 1"),
        (["eval-skill", "reach", "--sim-timestep", "0"], "--sim-timestep", "greater than or equal to"),
        (["evaluate", "tasks/stool.yaml", "--episodes", "0"], "--episodes", "greater than or equal to 1"),
        (["bank", "place", "--episodes", "0"], "--episodes", "greater than or equal to 1"),
        (["train-task", "tasks/stool.yaml", "--timesteps", "0"], "--timesteps", "greater than or equal to 1"),
        (
            ["train-task", "tasks/stool.yaml", "--hours", "1", "--target-success", "2"],
            "--target-success",
            "less",
        ),
        (["eval-skill", "reach", "--episodez", "3"], "--episodez", "Possible options: --episodes"),
    ],
)
def test_options_are_checked_before_any_work(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, args: list[str], option: str, message: str
) -> None:
    monkeypatch.chdir(tmp_path)
    res = _main(monkeypatch, *args)
    line = _one_line_error(res)
    assert res.returncode == 2 and option in line and message in line, line
    assert "--help" in line  # where to look
    assert not any(tmp_path.iterdir())  # nothing written


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["eval-skill", "reach", "--policy", "oracel"], "did you mean 'oracle'?"),
        (["bank", "place", "--policy", "libary"], "did you mean 'library'?"),
        (
            ["train-task", "tasks/stool.yaml", "--timesteps", "64", "--algo", "masked-ppo"],
            "did you mean 'maskable-ppo'?",
        ),
        (
            ["train-task", "tasks/stool.yaml", "--timesteps", "64", "--actors", "skill"],
            "did you mean 'skills'?",
        ),
        (["evaluate", "tasks/stool.yaml", "--policy", "oracel"], "did you mean 'oracle'?"),
    ],
)
def test_closed_choices_suggest_the_close_one(
    monkeypatch: pytest.MonkeyPatch, args: list[str], message: str
) -> None:
    line = _one_line_error(_main(monkeypatch, *args))
    assert message in line, line


def test_help_shows_each_paragraph_wrapped_to_the_terminal_not_to_the_source(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    monkeypatch.setenv("COLUMNS", "200")
    res = _main(monkeypatch, "train-task", "--help")
    assert res.returncode == 0
    # Two source lines of the docstring, one line on a wide terminal.
    assert "eval.jsonl, tb/ and at the end model.zip, report.md, final.json" in res.stdout


def test_a_missing_curriculum_or_hparams_file_names_its_option(
    monkeypatch: pytest.MonkeyPatch, tmp_path: Path
) -> None:
    for args in (
        ["train-task", "tasks/kitchen.yaml", "--curriculum", "nofile.yaml"],
        ["train-skill", "reach", "--curriculum", "nofile.yaml"],
        ["train-task", "tasks/kitchen.yaml", "--hparams", str(tmp_path)],
    ):
        line = _one_line_error(_main(monkeypatch, *args))
        assert f"Invalid value for '{args[2]}'" in line, line
