"""Warm-up and the compiled-code cache: `_core` is a leaf, the cache folder is chosen without
touching the environment, and only a damaged cache (never a bug) is deleted and rebuilt."""

import ast
import importlib.util
import os
import pickle
import re
import subprocess
import sys
import warnings
from pathlib import Path

import pytest

import mprrt
import mprrt._core as core
from mprrt.planning import compilation
from mprrt.planning.base import Planner
from mprrt.planning.warmup import CacheWarning, warmup, warmup_for

CORE = Path(core.__file__).parent


def mprrt_imports(source: str, package: str) -> list[str]:
    """The mprrt modules ``source`` (a module of ``package``) imports, anywhere in it."""
    found = []
    base = package.split(".")
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Import):
            found += [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level == 0:
                found.append(node.module)
                continue
            parent = ".".join(base[: len(base) - node.level + 1])
            if node.module:
                found.append(f"{parent}.{node.module}")
            else:  # from . import kernels: each name is a module
                found += [f"{parent}.{a.name}" for a in node.names]
    return [name for name in found if name == "mprrt" or name.startswith("mprrt.")]


def test_the_import_finder_sees_relative_and_lazy_imports():
    source = "from . import kernels\nfrom ..errors import X\ndef f():\n    from ..planning import plan\n"
    assert mprrt_imports(source, "mprrt._core") == ["mprrt._core.kernels", "mprrt.errors", "mprrt.planning"]


def test_core_is_a_leaf():
    files = sorted(CORE.glob("*.py"))
    assert CORE / "__init__.py" in files and CORE / "kernels.py" in files
    for path in files:
        for name in mprrt_imports(path.read_text(), "mprrt._core"):
            ok = name == "mprrt._core" or name.startswith("mprrt._core.") or name == "mprrt.errors"
            assert ok, f"{path.name} imports {name}: _core may import only itself and mprrt.errors"


def test_every_kernel_module_sets_the_cache_up_before_its_kernels():
    # numba reads the cache folder and the locators when a function is decorated: a module that
    # took njit from numba itself could define its kernels before _jit set the cache up.
    for path in sorted(CORE.glob("*.py")):
        source = path.read_text()
        if re.search(r"^@njit", source, re.MULTILINE):
            assert "from ._jit import njit" in source, f"{path.name} must take njit from _jit"
            assert "from numba import njit" not in source, path.name


def test_a_collision_index_loads_no_numba():
    # The index fills the kernels' arrays at the slots _core.layout names; importing that must
    # not load numba (0.3 s) for a map that is only shown, converted or validated.
    code = (
        "import sys, mprrt\n"
        "world = mprrt.load_map('tests/data/maps/depot.yaml')\n"
        "world.collision_index(0.3)\n"
        "import mprrt._core.layout, mprrt._core.structs\n"
        "assert 'numba' not in sys.modules, 'numba loaded'\n"
        "import mprrt._core.kernels\n"
        "assert 'numba' in sys.modules\n"
    )
    subprocess.run([sys.executable, "-c", code], check=True, cwd=CORE.parents[2])


def test_the_sources_stamp_covers_every_module_of_the_core(tmp_path, monkeypatch):
    # Kernels inline kernels of other modules, and numba checks a cache against one file: the
    # core's stamp is a digest of all of its modules, so editing any one recompiles them all.
    copy = tmp_path / "_core"
    copy.mkdir()
    for path in CORE.glob("*.py"):
        (copy / path.name).write_bytes(path.read_bytes())
    monkeypatch.setattr(core, "_HERE", copy)
    monkeypatch.setattr(core, "_STAMP", [])
    before = core.sources_stamp()
    assert core.sources_stamp() == before  # computed once
    for name in ("rng.py", "nearest.py", "layout.py"):
        monkeypatch.setattr(core, "_STAMP", [])
        with (copy / name).open("a") as f:
            f.write("# edited\n")
        after = core.sources_stamp()
        assert after != before
        before = after


def test_a_kernel_is_cached_against_the_cores_stamp():
    from mprrt._core import rrt

    cache = getattr(rrt.rrt_iterate, "_cache", None)
    locator = getattr(getattr(cache, "_impl", None), "locator", None)
    if locator is None:
        pytest.skip("kernels are not compiled here (NUMBA_DISABLE_JIT)")
    assert locator.get_source_stamp() == core.sources_stamp()
    assert Path(locator.get_cache_path()) in core.cache_folders()


def test_cache_folder_choice(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("")
    unwritable = blocker / "cache"  # a folder under a file cannot exist
    writable = tmp_path / "pycache"
    fallback = tmp_path / "user" / "mprrt" / "numba"
    # The user's choice stands, even one numba cannot write (numba then falls back by itself).
    assert core.choose_cache_dir(str(unwritable), unwritable, [fallback]) is None
    assert core.choose_cache_dir("", writable, [fallback]) is None  # numba's default will do
    assert writable.is_dir() and not fallback.exists()
    assert core.choose_cache_dir("", unwritable, [unwritable / "x", fallback]) == str(fallback)
    assert core.choose_cache_dir("", unwritable, [unwritable / "x"]) is None


def test_importing_the_core_leaves_the_environment_alone():
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"}
    code = (
        "import os; before = dict(os.environ)\n"
        "import mprrt._core, mprrt._core.kernels, numba\n"
        "assert dict(os.environ) == before\n"
        "print(repr(numba.config.CACHE_DIR))\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, check=True)
    chosen = ast.literal_eval(out.stdout.strip())
    if os.access(CORE / "__pycache__", os.W_OK):
        assert chosen == ""  # numba's default, the package's own __pycache__
    else:
        assert chosen.endswith(("mprrt/numba", "mprrt-numba"))


def test_an_unwritable_package_folder_sends_numba_to_the_user_cache(tmp_path, monkeypatch):
    import numba

    pycache, fallback = CORE / "__pycache__", tmp_path / "user" / "mprrt" / "numba"
    writable = core._writable
    monkeypatch.setattr(core, "_writable", lambda folder: folder != pycache and writable(folder))
    monkeypatch.setattr(core, "_user_folders", lambda: [fallback])
    monkeypatch.setattr(numba.config, "CACHE_DIR", "")  # as without NUMBA_CACHE_DIR; restored after
    environ = dict(os.environ)
    core._configure_cache()
    assert numba.config.CACHE_DIR == str(fallback) and dict(os.environ) == environ
    path = tmp_path / "defined_after.py"  # a function defined now caches there: the setting is honoured
    path.write_text(MODULE)
    assert load_module(path, "defined_after").double(2.0) == 4.0
    assert list(fallback.rglob("defined_after.double-*.nbi"))


def test_the_kernels_cache_folder_is_numbas():
    warmup("lattice")
    folders = core.cache_folders()
    assert folders and all(f.is_dir() for f in folders)
    assert any(folder.glob("lattice.lattice_expand-*.nbi") for folder in folders)
    assert str(folders[0]).startswith(os.environ["NUMBA_CACHE_DIR"])  # conftest's, for the session


MODULE = """
from numba import njit

@njit(cache=True)
def double(x):
    return 2.0 * x
"""


def load_module(path: Path, name: str):
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


DAMAGE = {
    "garbage": lambda data: b"garbage\n",  # text: pickle reads it as a malformed opcode
    "empty": lambda data: b"",
    "binary": lambda data: b"\xff\xfe\x00 not a pickle",
    "truncated": lambda data: data[: len(data) // 2],
}


@pytest.mark.parametrize("damage", sorted(DAMAGE))
def test_a_damaged_cache_file_is_a_cache_error(tmp_path, damage):
    path = tmp_path / f"cached_{damage}.py"
    path.write_text(MODULE)
    first = load_module(path, f"cached_{damage}_1")
    assert first.double(1.5) == 3.0
    files = sorted(Path(first.double.stats.cache_path).glob(f"cached_{damage}.double-*.nb[ic]"))
    assert files  # the index and the data
    for f in files:
        f.write_bytes(DAMAGE[damage](f.read_bytes()))
    second = load_module(path, f"cached_{damage}_2")  # a fresh dispatcher reads the damaged files
    with pytest.raises(core.CACHE_ERRORS) as info:
        second.double(1.5)
    assert core.is_cache_error(info.value)
    assert sorted(core.damaged_files(info.value)) == files  # the files of the function it was reading


def test_an_error_from_elsewhere_names_no_damaged_files():
    try:
        pickle.loads(b"garbage\n")
    except Exception as exc:
        assert core.damaged_files(exc) is None


def test_the_same_exceptions_elsewhere_are_not_cache_errors():
    for error in (ValueError("a bug"), EOFError(), TypeError("bad argument")):
        try:
            raise error
        except Exception as exc:
            assert not core.is_cache_error(exc)
    try:
        pickle.loads(b"garbage\n")  # unpickling, but not numba's cache
    except Exception as exc:
        assert not core.is_cache_error(exc)
    assert not core.is_cache_error(KeyboardInterrupt())


@pytest.fixture
def fresh(monkeypatch):
    """A warm-up that has compiled nothing yet, with a fake planner run."""
    monkeypatch.setattr(compilation, "_ready", set())
    calls = []

    def run(errors):
        def fake(planners):
            calls.append({p.kernels for p in planners})
            if errors:
                raise errors.pop(0)

        monkeypatch.setattr(compilation, "_run_kernels", fake)
        return calls

    return run


def test_a_planner_bug_surfaces(fresh, recwarn):
    calls = fresh([ValueError("a planner bug")])
    with pytest.raises(ValueError, match="a planner bug"):
        warmup("sst")
    assert calls == [{"sst"}] and not recwarn.list  # no retry, no warning
    assert compilation._ready == set()  # and the next call tries again
    warmup("sst")
    assert calls == [{"sst"}, {"sst"}] and warmup("sst") == 0.0


def test_a_cache_error_clears_the_cache_and_compiles_afresh(fresh, monkeypatch, tmp_path):
    calls = fresh([EOFError("Ran out of input")])
    cleared = []
    monkeypatch.setattr(core, "is_cache_error", lambda exc: isinstance(exc, EOFError))
    monkeypatch.setattr(
        core, "clear_cache", lambda: cleared.append(1) or [tmp_path / "kernels.f-1.py311.nbi"]
    )
    with pytest.warns(
        CacheWarning, match=r"EOFError: Ran out of input\); deleted its 1 files in .* compiling afresh"
    ):
        warmup("rrt-faithful", "lattice")
    assert calls == [{"rrt", "lattice"}, {"rrt", "lattice"}] and cleared == [1]
    assert warmup("rrt") == 0.0 and warmup("lattice") == 0.0


def test_a_damaged_kernel_is_deleted_alone_then_the_whole_cache(fresh, monkeypatch, tmp_path):
    calls = fresh([EOFError("one"), EOFError("two"), EOFError("three")])
    kernel = [tmp_path / "kernels.f-1.py311.nbi", tmp_path / "kernels.f-1.py311.1.nbc"]
    for f in kernel:
        f.write_bytes(b"garbage")
    cleared = []
    monkeypatch.setattr(core, "is_cache_error", lambda exc: isinstance(exc, EOFError))
    monkeypatch.setattr(core, "damaged_files", lambda exc: kernel)
    monkeypatch.setattr(
        core, "clear_cache", lambda: cleared.append(1) or [tmp_path / "kernels.g-2.py311.nbi"]
    )
    with pytest.warns(CacheWarning) as caught, pytest.raises(EOFError, match="three"):
        warmup("lattice")
    messages = [str(w.message) for w in caught]
    assert len(messages) == 2 and len(calls) == 3 and cleared == [1]
    assert "(EOFError: one); deleted that kernel's 2 files" in messages[0]
    assert not any(f.exists() for f in kernel)  # the first time, that kernel's files only
    assert "(EOFError: two); deleted its 1 files" in messages[1]  # then the whole cache
    assert compilation._ready == set()


def test_a_cache_that_fails_again_is_raised(fresh, monkeypatch):
    calls = fresh([EOFError("once"), EOFError("twice")])
    monkeypatch.setattr(core, "is_cache_error", lambda exc: isinstance(exc, EOFError))
    monkeypatch.setattr(core, "clear_cache", list)
    with pytest.warns(CacheWarning), pytest.raises(EOFError, match="twice"):
        warmup("ao-rrt")
    assert len(calls) == 2 and compilation._ready == set()


def test_warmup_for_a_planner_object(fresh):
    calls = fresh([])
    warmup_for(mprrt.planning.MotionPrimitiveRRT.faithful())
    warmup_for(mprrt.planning.MotionPrimitiveRRT())  # the same kernels: ready
    assert calls == [{"rrt"}]

    class Unknown(Planner):
        name = "unknown"

    assert warmup_for(Unknown()) == 0.0 and calls == [{"rrt"}]


def test_unknown_planner_names_the_planners():
    with pytest.raises(
        mprrt.InvalidInputError, match="no kernels for planner 'astar'; planners are rrt, rrt-faithful"
    ):
        warmup("rrt", "astar")


def test_warmup_warns_through_the_public_api(fresh, monkeypatch):
    fresh([EOFError("damaged")])
    monkeypatch.setattr(core, "is_cache_error", lambda exc: True)
    monkeypatch.setattr(core, "clear_cache", list)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        mprrt.warmup("lattice")
    assert [w.category for w in caught] == [CacheWarning]


def test_warmup_for_a_seeded_planner_compiles_the_lattice_too(fresh):
    calls = fresh([])
    warmup_for(mprrt.planning.StableSparseRRT(lattice_seed=True))
    assert calls == [{"sst", "lattice"}]


def test_the_warmup_runs_the_searches_without_solve(monkeypatch):
    # Each planner's search runs on the tiny problem directly: solve (which warms up) is never
    # re-entered, for any planner.
    monkeypatch.setattr(compilation, "_ready", set())

    def refuse(*args, **kwargs):
        raise AssertionError("the warm-up went through Planner.solve")

    monkeypatch.setattr(Planner, "solve", refuse)
    assert warmup() > 0.0 and compilation._ready == {"rrt", "sst", "ao-rrt", "lattice"}
