"""``mprrt plan``'s outputs are written all or none, never mixed with an older run's."""

from __future__ import annotations

import errno
import os
import shutil
import signal
from pathlib import Path

import pytest

import mprrt
from mprrt._atomic import OutputSet, atomic_path
from mprrt.cli import main
from mprrt.errors import MprrtError

# On one xdist worker: its module fixture plans and draws an earlier run once, not once a worker.
pytestmark = pytest.mark.xdist_group("test_outputs")

ALL_OUTPUTS = ["path.json", "plan.png", "cost.png", "robot.gif", "growth.gif"]
EVERY_OUTPUT_FLAG = [
    "--planner",
    "sst",
    "--max-iterations",
    "3000",
    "--plot-cost",
    "--animate",
    "--show-growth",
]


def run(capsys, *argv):
    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


def snapshot(folder: Path) -> dict[str, bytes | None]:
    """Every entry under ``folder``, hidden ones included: a file's bytes, None for a directory."""
    return {
        str(p.relative_to(folder)): None if p.is_dir() else p.read_bytes() for p in sorted(folder.rglob("*"))
    }


@pytest.fixture(scope="module")
def earlier_run(tmp_path_factory) -> Path:
    """The outputs of a real earlier run: path.json, plan.png and robot.gif."""
    out = tmp_path_factory.mktemp("earlier")
    code = main(["plan", "--map", "maze_small", "--primitives", "CAR1", "--animate", "--out", str(out)])
    assert code == 0
    assert_valid(out / "path.json")
    return out


def assert_valid(path_file: Path) -> None:
    """The path a run wrote passes the independent check."""
    doc = mprrt.pathfile.read_path_file(path_file)
    assert mprrt.validate_document(doc, mprrt.load_map("maze_small")).ok


@pytest.mark.parametrize("in_the_way", ALL_OUTPUTS)
def test_a_directory_in_the_way_fails_before_anything_is_written(tmp_path, capsys, in_the_way):
    for name in ALL_OUTPUTS:
        (tmp_path / name).write_bytes(f"an earlier run's {name}".encode())
    (tmp_path / in_the_way).unlink()
    (tmp_path / in_the_way).mkdir()
    before = snapshot(tmp_path)
    code, out, err = run(
        capsys, "plan", "--map", "maze_small", "--primitives", "CAR1", *EVERY_OUTPUT_FLAG, "--out", tmp_path
    )
    assert code == 2 and out == ""
    assert err == f"mprrt: error: cannot write {str(tmp_path / in_the_way)!r}: it is a directory\n"
    assert snapshot(tmp_path) == before


def test_an_out_folder_under_a_file_fails_before_anything_is_written(tmp_path, capsys):
    (tmp_path / "file").write_text("not a folder")
    code, _, err = run(
        capsys, "plan", "--map", "maze_small", "--primitives", "CAR1", "--out", tmp_path / "file/out"
    )
    assert code == 2
    assert err == (
        f"mprrt: error: cannot write {str(tmp_path / 'file/out/plan.png')!r}: "
        f"{str(tmp_path / 'file')!r} is not a directory\n"
    )
    assert snapshot(tmp_path) == {"file": b"not a folder"}


@pytest.mark.parametrize("writer", ["mprrt.viz.animate_path", "mprrt.pathfile.write_path_file"])
def test_ctrl_c_while_writing_leaves_the_earlier_run_as_it_was(
    tmp_path, capsys, monkeypatch, earlier_run, writer
):
    out = tmp_path / "out"
    shutil.copytree(earlier_run, out)
    before = snapshot(out)

    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(writer, interrupted)  # after plan.png (and robot.gif) are drawn
    code, stdout, err = run(capsys, "plan", "--map", "maze_small", "--primitives", "CAR1", "--seed", "7",
                            "--animate", "--out", out)  # fmt: skip
    assert code == 130 and stdout == ""
    assert err == "mprrt: interrupted\n"
    assert snapshot(out) == before  # no temporary file either


@pytest.fixture
def fresh_sigint():
    """Ctrl-C as a program started from a terminal has it: the default handler, not blocked.

    Not always so in the test process: one started as a background job (``make test &``, a
    script's ``cmd &``) inherits SIGINT ignored, and Python then installs no handler of its own.
    The CLI rightly keeps an ignored Ctrl-C ignored, so the run ended with status 0; that, not
    another test, is why the full suite once failed here in the background and passed when run
    again (conftest's check after every test finds no test that leaves SIGINT changed). What the
    test found is put back afterwards, and said in the failure message."""
    found = (signal.getsignal(signal.SIGINT), signal.pthread_sigmask(signal.SIG_UNBLOCK, [signal.SIGINT]))
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    yield f"found SIGINT handler {found[0]!r}, blocked signals {sorted(found[1])}"
    signal.signal(signal.SIGINT, previous)
    signal.pthread_sigmask(signal.SIG_SETMASK, found[1])


def test_ctrl_c_while_renaming_waits_until_the_set_is_in_place(tmp_path, capsys, monkeypatch, earlier_run,
                                                                fresh_sigint):  # fmt: skip
    out = tmp_path / "out"
    shutil.copytree(earlier_run, out)
    before = snapshot(out)
    rename = os.replace

    def replace(src, dst):
        if Path(dst) == out / "plan.png":  # the first of the set's renames
            signal.raise_signal(signal.SIGINT)
        rename(src, dst)

    monkeypatch.setattr(os, "replace", replace)
    code, stdout, err = run(capsys, "plan", "--map", "maze_small", "--primitives", "CAR1", "--seed", "7",
                            "--out", out)  # fmt: skip
    assert (code, stdout, err) == (130, "", "mprrt: interrupted\n"), fresh_sigint
    after = snapshot(out)
    assert sorted(after) == sorted(before) == ["path.json", "plan.png", "robot.gif"]
    # the new run's path file and figure, both; this run draws no robot.gif
    assert after["path.json"] != before["path.json"] and after["plan.png"] != before["plan.png"]
    assert_valid(out / "path.json")


@pytest.mark.parametrize("named", [True, False])
def test_a_write_error_names_the_users_file(tmp_path, capsys, monkeypatch, earlier_run, named):
    out = tmp_path / "out"
    shutil.copytree(earlier_run, out)
    before = snapshot(out)

    def full_disk(result, path, **kwargs):
        if named:
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC), str(path))
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))  # as write() raises it

    monkeypatch.setattr("mprrt.viz.plot_plan", full_disk)
    code, _, err = run(capsys, "plan", "--map", "maze_small", "--primitives", "CAR1", "--out", out)
    assert code == 2
    assert err == f"mprrt: error: {out / 'plan.png'}: No space left on device\n"
    assert snapshot(out) == before


def test_a_new_run_replaces_the_whole_set(tmp_path, capsys, earlier_run):
    out = tmp_path / "out"
    shutil.copytree(earlier_run, out)
    before = snapshot(out)
    code, stdout, _ = run(capsys, "plan", "--map", "maze_small", "--primitives", "CAR1", "--seed", "7",
                          "--out", out)  # fmt: skip
    assert code == 0
    assert stdout.endswith(f"-> {out / 'path.json'}, {out / 'plan.png'}\n")
    after = snapshot(out)
    assert sorted(after) == sorted(before)  # no temporary file left
    assert after["path.json"] != before["path.json"] and after["plan.png"] != before["plan.png"]
    assert_valid(out / "path.json")


def test_animate_names_the_users_file(tmp_path, capsys, monkeypatch, earlier_run):
    gif = tmp_path / "robot.gif"
    real_open = os.open

    def no_permission(path, *args, **kwargs):
        if Path(path).name.startswith(".robot.gif."):  # the temporary file beside robot.gif
            raise PermissionError(errno.EACCES, os.strerror(errno.EACCES), str(path))
        return real_open(path, *args, **kwargs)

    monkeypatch.setattr(os, "open", no_permission)
    code, _, err = run(capsys, "animate", earlier_run / "path.json", "--out", gif)
    assert code == 2
    assert err == f"mprrt: error: {gif}: Permission denied\n"
    assert list(tmp_path.iterdir()) == []


def test_atomic_path_messages_name_the_target(tmp_path):
    target = tmp_path / "robot.mp4"
    with pytest.raises(MprrtError) as info, atomic_path(target) as tmp:
        raise MprrtError(f"ffmpeg failed to encode the MP4: {tmp}: No space left on device")
    assert str(info.value) == f"ffmpeg failed to encode the MP4: {target}: No space left on device"
    assert list(tmp_path.iterdir()) == []


def test_output_set_removes_the_folders_it_made(tmp_path):
    outputs = OutputSet([tmp_path / "a/b/one.txt", tmp_path / "a/two.txt"])
    with pytest.raises(RuntimeError), outputs:
        with outputs.stage(tmp_path / "a/b/one.txt") as tmp:
            tmp.write_text("one")
        raise RuntimeError("drawing failed")
    assert list(tmp_path.iterdir()) == []
    with pytest.raises(ValueError, match="not one of"):
        outputs.stage(tmp_path / "three.txt").__enter__()


@pytest.mark.parametrize("before", ["default", "custom", "ignored"])
def test_a_ctrl_c_held_back_during_the_renames_is_dealt_with_as_the_handler_before_would(before):
    """The Ctrl-C is held while the body runs and then handled as the handler in place before
    would have handled it, before the block has ended: a KeyboardInterrupt by default."""
    from mprrt._atomic import _sigint_deferred

    calls = []
    handlers = {"default": signal.default_int_handler, "custom": lambda signum, frame: calls.append(signum),
                "ignored": signal.SIG_IGN}  # fmt: skip
    previous = signal.signal(signal.SIGINT, handlers[before])
    ran = []
    try:
        raised = False
        try:
            with _sigint_deferred():
                signal.raise_signal(signal.SIGINT)
                ran.append("the rest of the body")
        except KeyboardInterrupt:
            raised = True
        assert ran == ["the rest of the body"]
        assert raised == (before == "default") and calls == ([signal.SIGINT] if before == "custom" else [])
        assert signal.getsignal(signal.SIGINT) is handlers[before]
    finally:
        signal.signal(signal.SIGINT, previous)
