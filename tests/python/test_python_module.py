"""knitsim's Python module against the knitsim command: the same spec must give the same data.

Every function is compared with the CLI's output for the same spec (written to a spec file for
the CLI, given as keywords in Python), then its arrays' shapes and dtypes, its errors, and that
no bad spec takes the interpreter down.
"""

from __future__ import annotations

import ast
import csv
import io
import json
import os
import math
import pathlib
import random
import subprocess
import sys
import threading
import time

import numpy as np
import pytest

import knitsim

SPECS = [
    {"courses": 3, "wales": 4},
    {"courses": 2, "wales": 5, "loop_width": 0.8, "thickness": 0.35, "origin": [1.5, -2.0, 0.25]},
    {"courses": 4, "wales": 3, "stitch_length": 3.0, "relaxation_state": "wet-relaxed",
     "yarn_count": "30Ne", "colors": ["#1d3557", "#f1faee"]},
    {"courses": 3, "wales": 2, "yarn_diameters": [0.16, 0.2, 0.18], "colors": ["#c0392b"]},
]


def spec_id(spec: dict) -> str:
    return ",".join(f"{k}={v}" for k, v in spec.items())


def read_csv(data: bytes) -> tuple[list[str], np.ndarray]:
    text = data.decode()
    header = next(csv.reader(io.StringIO(text)))
    values = np.loadtxt(io.StringIO(text), delimiter=",", skiprows=1, ndmin=2)
    return header, values


# --- path -----------------------------------------------------------------------------------------


@pytest.mark.parametrize("spec", SPECS, ids=spec_id)
@pytest.mark.parametrize("samples", [1, 7, 16])
def test_path_is_the_cli_path(cli, spec, samples):
    header, rows = read_csv(cli.run("path", "--samples-per-loop", str(samples), spec=spec).stdout)
    p = knitsim.Fabric(**spec).path(samples_per_loop=samples)
    column = {name: rows[:, k] for k, name in enumerate(header)}
    np.testing.assert_array_equal(p["course"], column["course"].astype(np.int32))
    # The CLI prints shortest round-trip numbers: the same doubles, to the last bit.
    np.testing.assert_array_equal(p["xyz"], np.column_stack([column["x"], column["y"], column["z"]]))
    for name in ("yarn", "wale"):  # once the CLI writes them too
        if name in column:
            np.testing.assert_array_equal(p[name], column[name].astype(np.int32), err_msg=name)


@pytest.mark.parametrize("spec", SPECS, ids=spec_id)
def test_path_shapes_dtypes_and_ids(spec):
    f = knitsim.Fabric(**spec)
    m, n = f.courses, f.wales
    for samples in (1, 5, 64):
        p = f.path(samples_per_loop=samples)
        count = m * (n * samples + 1)
        assert set(p) == {"course", "yarn", "wale", "xyz"}
        for name in ("course", "yarn", "wale"):
            assert p[name].dtype == np.int32 and p[name].shape == (count,), name
        assert p["xyz"].dtype == np.float64 and p["xyz"].shape == (count, 3)
        assert p["xyz"].flags.c_contiguous
        # Row r of a course is at u = r / S: the wale is floor(u), the last sample in wale n-1.
        u = np.tile(np.arange(n * samples + 1) / samples, m)
        np.testing.assert_array_equal(p["wale"], np.minimum(np.floor(u), n - 1).astype(np.int32))
        np.testing.assert_array_equal(p["course"], np.repeat(np.arange(m), n * samples + 1))
        # The yarn of each course: its stripe's index, as curves() says.
        yarns = np.array([c["yarn"] for c in f.curves()], dtype=np.int32)
        np.testing.assert_array_equal(p["yarn"], np.repeat(yarns, n * samples + 1))
    assert f.path()["xyz"].shape == (m * (n * 64 + 1), 3)  # 64 by default


# --- curves -------------------------------------------------------------------------------------


@pytest.mark.parametrize("spec", SPECS, ids=spec_id)
def test_curves_are_the_cli_curves(cli, spec):
    expected = json.loads(cli.run("curve", "--format", "json", spec=spec).stdout)["courses"]
    curves = knitsim.Fabric(**spec).curves()
    assert len(curves) == len(expected) == spec["courses"]
    for got, want in zip(curves, expected):
        assert set(got) == set(want)
        assert got["course"] == want["course"] and got["degree"] == want["degree"] == 3
        for key in ("knots", "weights", "control_points", "data_points", "data_parameters"):
            assert got[key].dtype == np.float64, key
            np.testing.assert_array_equal(got[key], np.array(want[key]), err_msg=key)
        assert got["control_points"].ndim == 2 and got["control_points"].shape[1] == 3
        assert got["data_points"].shape == (16 * spec["wales"] + 1, 3)


# --- spec ---------------------------------------------------------------------------------------


@pytest.mark.parametrize("spec", SPECS, ids=spec_id)
def test_spec_is_the_resolved_spec_and_rebuilds_the_fabric(spec):
    f = knitsim.Fabric(**spec)
    s = f.spec
    assert isinstance(s, dict)
    for key, value in spec.items():
        assert s[key] == value, key
    if "stitch_length" in spec:  # W, C, H derived from it are left to it
        assert "loop_width" not in s and "loop_height" not in s
    again = knitsim.Fabric(**s)
    assert again.spec == s
    np.testing.assert_array_equal(again.path(samples_per_loop=8)["xyz"], f.path(samples_per_loop=8)["xyz"])


def test_from_spec_file_dict_and_overrides_are_the_cli_spec_option(cli, tmp_path):
    spec = {"courses": 2, "wales": 3, "loop_width": 0.8, "colors": ["#1d3557", "#f1faee"]}
    path = cli.spec_file(spec)
    _, rows = read_csv(cli.run("path", "--samples-per-loop", "8", "--spec", path, "-W", "0.9").stdout)
    for f in (
        knitsim.Fabric.from_spec(path, loop_width=0.9),
        knitsim.Fabric.from_spec(pathlib.Path(path), loop_width=0.9),
        knitsim.Fabric.from_spec(dict(spec), loop_width=0.9),
        knitsim.Fabric.from_spec({**spec, "loop_width": 0.9}),
    ):
        assert f.spec["loop_width"] == 0.9 and f.spec["colors"] == spec["colors"]
        np.testing.assert_array_equal(f.path(samples_per_loop=8)["xyz"], rows[:, 3:6])  # course,yarn,wale,x,y,z


def test_numpy_values_are_taken_as_numbers():
    f = knitsim.Fabric(courses=np.int64(3), wales=np.int32(2), loop_width=np.float32(0.75),
                       origin=np.array([0.0, 1.0, 2.0]), relax=np.bool_(False))
    assert f.spec["courses"] == 3 and f.spec["wales"] == 2 and f.spec["origin"] == [0.0, 1.0, 2.0]
    assert f.spec["loop_width"] == float(np.float32(0.75))


# --- analyze ------------------------------------------------------------------------------------


ANALYZE_SPECS = SPECS + [
    {"stitch_length": 2.8, "yarn_count": "20tex", "relaxation_state": "fully-relaxed"},
    {"courses": 2, "wales": 2, "relax": True},
    {"courses": 1, "wales": 1},
]


@pytest.mark.parametrize("spec", ANALYZE_SPECS, ids=spec_id)
def test_analyze_is_the_cli_analyze_json(cli, spec):
    expected = json.loads(cli.run("analyze", "--json", spec=spec).stdout)
    assert knitsim.Fabric(**spec).analyze() == expected


@pytest.mark.parametrize("spec", [{"courses": 2, "wales": 2, "relax": "physical"},
                                  {"courses": 2, "wales": 2, "relax": True, "pattern": "rib-1x1"}],
                         ids=spec_id)
def test_analyze_reports_the_physical_relaxation_as_the_cli(cli, spec):
    expected = json.loads(cli.run("analyze", "--json", spec=spec).stdout)
    got = knitsim.Fabric(**spec).analyze()
    r = got["relaxation"]
    for key in ("bending_energy", "contact_energy", "length_energy", "gradient_norm",
                "gradient_tolerance", "iterations", "seconds", "converged", "accepted",
                "loop_width_mm", "course_spacing_mm", "clearance_mm", "max_stretch"):
        assert key in r, key
    assert r["method"] == "physical"
    assert r["converged"] is (r["gradient_norm"] <= r["gradient_tolerance"])
    assert r["accepted"] == ("stationary" if r["converged"] else "feasible")
    assert r["seconds"] > 0
    # The same relaxation as the CLI's, but for the time it took.
    del r["seconds"], expected["relaxation"]["seconds"]
    assert got == expected


# --- mesh and export ----------------------------------------------------------------------------


def read_ply(data: bytes) -> dict:
    end = data.index(b"end_header\n") + len(b"end_header\n")
    header = data[:end].decode().splitlines()
    vertices = int(next(l for l in header if l.startswith("element vertex")).split()[2])
    faces = int(next(l for l in header if l.startswith("element face")).split()[2])
    vertex = np.dtype([("p", "<f4", 3), ("n", "<f4", 3), ("c", "u1", 3)])
    face = np.dtype([("count", "u1"), ("i", "<u4", 3)])
    v = np.frombuffer(data, vertex, vertices, end)
    f = np.frombuffer(data, face, faces, end + vertices * vertex.itemsize)
    assert (f["count"] == 3).all()
    return {"positions": v["p"], "normals": v["n"], "colors": v["c"], "indices": f["i"]}


SWEEPS = [
    {"samples_per_loop": 8, "sides": 6},
    {"samples_per_loop": 12, "sides": 8, "cross_section": "lenticular", "aspect": 2.0},
    {"samples_per_loop": 4, "sides": 4, "style": "spheres"},
]


def sweep_args(options: dict) -> list[str]:
    return [a for k, v in options.items() for a in (f"--{k.replace('_', '-')}", str(v))]


@pytest.mark.parametrize("sweep", SWEEPS, ids=spec_id)
@pytest.mark.parametrize("spec", SPECS[1:], ids=spec_id)
def test_mesh_is_the_exported_ply(cli, tmp_path, spec, sweep):
    ply = tmp_path / "cli.ply"
    cli.run("export", str(ply), *sweep_args(sweep), spec=spec)
    want = read_ply(ply.read_bytes())
    mesh = knitsim.Fabric(**spec).mesh(**sweep)
    v, f = len(want["positions"]), len(want["indices"])
    assert set(mesh) == {"positions", "normals", "uvs", "colors", "indices"}
    for name, dtype, shape in [("positions", np.float32, (v, 3)), ("normals", np.float32, (v, 3)),
                               ("uvs", np.float32, (v, 2)), ("colors", np.float32, (v, 3)),
                               ("indices", np.uint32, (f, 3))]:
        assert mesh[name].dtype == dtype and mesh[name].shape == shape, name
    np.testing.assert_array_equal(mesh["positions"], want["positions"])
    np.testing.assert_array_equal(mesh["indices"], want["indices"])
    # The writer renormalises in single precision.
    np.testing.assert_allclose(mesh["normals"], want["normals"], atol=2e-7)
    np.testing.assert_array_equal(np.rint(mesh["colors"] * 255).astype(np.uint8), want["colors"])
    assert mesh["indices"].max() < v


@pytest.mark.parametrize("extension", ["glb", "gltf", "ply", "obj", "stl"])
def test_export_writes_the_cli_files(cli, tmp_path, extension):
    spec = {"courses": 3, "wales": 2, "colors": ["#1d3557", "#f1faee"]}
    options = {"samples_per_loop": 8, "sides": 5}
    ours, theirs = tmp_path / "py", tmp_path / "cli"
    ours.mkdir()
    theirs.mkdir()
    knitsim.Fabric(**spec).export(ours / f"a.{extension}", **options)
    cli.run("export", str(theirs / f"a.{extension}"), *sweep_args(options), spec=spec)
    names = sorted(p.name for p in theirs.iterdir())
    assert sorted(p.name for p in ours.iterdir()) == names  # .obj brings its .mtl, nothing else
    for name in names:
        assert (ours / name).read_bytes() == (theirs / name).read_bytes(), name


def test_export_instancing_and_str_path(cli, tmp_path):
    spec = {"courses": 4, "wales": 4}
    knitsim.Fabric(**spec).export(str(tmp_path / "py.glb"), instancing=True)
    cli.run("export", str(tmp_path / "cli.glb"), "--instancing", spec=spec)
    assert (tmp_path / "py.glb").read_bytes() == (tmp_path / "cli.glb").read_bytes()


# --- errors -------------------------------------------------------------------------------------

BAD_SPECS = [
    {"loop_width": -1},
    {"loop_height": 0},
    {"courses": 0},
    {"wales": 2.5},
    {"wales": 200000},
    {"courses": 100000, "wales": 1000},
    {"loop_width": "0.8"},
    {"origin": [1, 2]},
    {"colors": ["red"]},
    {"colors": [1, 2]},
    {"yarn_diameters": [0.2, -0.1]},
    {"yarn_count": "thirty"},
    {"relaxation_state": "soggy"},
    {"stitch_length": 0},
    {"fibre_density": -2},
    {"relax": "yes"},
    {"no_such_key": 1},
    {"thickness": None},
]


@pytest.mark.parametrize("spec", BAD_SPECS, ids=spec_id)
def test_bad_spec_raises_the_cli_error_with_its_field(cli, spec):
    code, message = cli.error("points", spec=spec)
    assert code == 2
    with pytest.raises(knitsim.InvalidInputError) as caught:
        knitsim.Fabric(**spec)
    error = caught.value
    assert isinstance(error, ValueError) and isinstance(error, knitsim.Error)
    assert str(error) == message
    if isinstance(error, knitsim.InvalidParameterError):
        assert message.startswith(error.field + ": ")
        assert error.field in spec or error.field == "courses" or error.field == "wales"


def test_invalid_parameter_error_is_a_value_error_with_field():
    with pytest.raises(ValueError) as caught:
        knitsim.Fabric(loop_width=-1)
    assert type(caught.value) is knitsim.InvalidParameterError
    assert caught.value.field == "loop_width"
    assert str(caught.value) == "loop_width: must be a finite length in mm greater than 0, got -1"
    import pickle
    again = pickle.loads(pickle.dumps(caught.value))
    assert again.field == "loop_width" and str(again) == str(caught.value)


@pytest.mark.parametrize("value", [object(), b"0.8", {1, 2}, float("nan"), float("inf"), 10**400, -10**30])
def test_python_only_values_name_the_field(value):
    with pytest.raises(knitsim.InvalidParameterError) as caught:
        knitsim.Fabric(loop_width=value)
    assert caught.value.field == "loop_width"


def test_a_list_holding_itself_is_an_error_not_a_crash():
    loop: list = []
    loop.append(loop)
    with pytest.raises(knitsim.InvalidParameterError) as caught:
        knitsim.Fabric(origin=loop)
    assert caught.value.field == "origin"


def test_spec_file_errors_are_the_cli_errors(cli, tmp_path):
    missing = str(tmp_path / "missing.json")
    broken = tmp_path / "broken.json"
    broken.write_text('{"courses": 3,')
    listed = tmp_path / "list.json"
    listed.write_text("[1, 2]")
    for path in (missing, str(broken), str(listed)):
        code, message = cli.error("points", "--spec", path)
        assert code == 2
        with pytest.raises(knitsim.SpecFileError) as caught:
            knitsim.Fabric.from_spec(path)
        assert str(caught.value) == message
    with pytest.raises(knitsim.SpecFileError):
        knitsim.Fabric.from_spec({1: 2})
    with pytest.raises(TypeError):
        knitsim.Fabric.from_spec(42)
    with pytest.raises(TypeError):
        knitsim.Fabric(3)


@pytest.mark.parametrize(
    "call, args, cli_args",
    [
        ("path", {"samples_per_loop": 0}, None),
        ("path", {"samples_per_loop": 4097}, None),
        ("path", {"samples_per_loop": "8"}, None),
        ("mesh", {"sides": 2}, ["export", "x.ply", "--sides", "2"]),
        ("mesh", {"samples_per_loop": 3}, ["export", "x.ply", "--samples-per-loop", "3"]),
        ("mesh", {"cross_section": "square"}, ["export", "x.ply", "--cross-section", "square"]),
        ("mesh", {"aspect": 0.5, "cross_section": "ellipse"},
         ["export", "x.ply", "--aspect", "0.5", "--cross-section", "ellipse"]),
        ("mesh", {"style": "knots"}, ["export", "x.ply", "--style", "knots"]),
        ("mesh", {"sides": 6.5}, None),
        ("mesh", {"sides": True}, None),
        ("export", {"path": "x.fbx"}, ["export", "x.fbx"]),
    ],
)
def test_option_errors_name_the_field(cli, tmp_path, monkeypatch, call, args, cli_args):
    monkeypatch.chdir(tmp_path)
    f = knitsim.Fabric(courses=2, wales=2)
    with pytest.raises(knitsim.InvalidParameterError) as caught:
        getattr(f, call)(**args)
    field = caught.value.field
    assert field in args or (field == "output" and "path" in args)
    if cli_args:
        code, message = cli.error(*cli_args, "-m", "2", "-n", "2")
        # The CLI names the option as written (--sides, the text quoted); Python the keyword.
        def plain(text):
            head, _, rest = text.partition(": ")
            return head.lstrip("-").replace("-", "_") + ": " + rest.replace("'", "")
        assert code == 2 and plain(str(caught.value)) == plain(message)
    assert not list(tmp_path.iterdir())


def test_unknown_keywords_are_type_errors():
    f = knitsim.Fabric(courses=2, wales=2)
    with pytest.raises(TypeError, match="unexpected keyword argument 'colour'"):
        f.mesh(colour="red")
    with pytest.raises(TypeError):
        f.export("a.ply", width=3)
    with pytest.raises(TypeError):
        knitsim.render(f, sides=8, dpi=300)


def test_runtime_failures_are_runtime_errors_and_leave_no_file(cli, tmp_path):
    f = knitsim.Fabric(courses=2, wales=2)
    target = tmp_path / "no" / "such" / "folder" / "a.glb"
    code, message = cli.error("export", str(target), "-m", "2", "-n", "2")
    assert code == 1
    with pytest.raises(knitsim.IoError) as caught:
        f.export(target)
    assert isinstance(caught.value, RuntimeError) and isinstance(caught.value, knitsim.RuntimeFailure)
    assert str(caught.value) == message
    folder = tmp_path / "a-folder.ply"
    folder.mkdir()
    with pytest.raises(knitsim.IoError):
        f.export(folder)
    assert list(tmp_path.iterdir()) == [folder] and not list(folder.iterdir())


FUZZ_CHILD = r"""
import math, random, sys
import knitsim

KEYS = {
    "loop_width": "length", "loop_height": "length", "yarn_diameter": "length",
    "course_spacing": "length", "thickness": "length", "courses": "count", "wales": "count",
    "origin": "point", "colors": "colors", "yarn_diameters": "lengths", "stitch_length": "length",
    "relaxation_state": "state", "yarn_count": "count_text", "yarn_tex": "length",
    "fibre_density": "length", "relax": "flag",
}
seed = int(sys.argv[1])
rng = random.Random(seed)

def anything():
    return rng.choice([None, True, 0, -1, 1.5, -0.0, float("nan"), float("inf"), 1e308, 2**70,
                       "", "abc", "0.8", [], [1], {"a": 1}, [[[]]], "#12345g"])

def value(kind):
    if rng.random() < 0.25:
        return anything()
    if kind == "length":
        return rng.choice([rng.uniform(-1, 4), rng.uniform(0.05, 2), 0.0, 1e-9, 50.0])
    if kind == "count":
        return rng.choice([rng.randint(-2, 6), rng.randint(1, 4), 10**6])
    if kind == "point":
        return [rng.uniform(-5, 5) for _ in range(rng.choice([3, 3, 2, 4]))]
    if kind == "colors":
        return ["#%06x" % rng.randrange(1 << 24) for _ in range(rng.randint(0, 3))] + rng.choice([[], ["#zz"]])
    if kind == "lengths":
        return [rng.uniform(-0.1, 0.5) for _ in range(rng.randint(0, 3))]
    if kind == "state":
        return rng.choice(["dry-relaxed", "wet-relaxed", "fully-relaxed", "wet", "x"])
    if kind == "count_text":
        return rng.choice(["30Ne", "20tex", "40Nm", "0tex", "-3Ne", "30", "tex", "1e400tex"])
    if kind == "flag":
        return rng.random() < 0.1  # relax is slow: rarely
    raise AssertionError(kind)

ok = bad = 0
for trial in range(int(sys.argv[2])):
    spec = {k: value(kind) for k, kind in KEYS.items() if rng.random() < 0.3}
    if rng.random() < 0.05:
        spec[rng.choice(["nonsense", "loopwidth", "Courses"])] = 1
    print(seed, trial, repr(spec), flush=True)  # the last line names the spec, should it crash
    try:
        f = knitsim.Fabric(**spec)
    except (knitsim.Error, ValueError) as e:
        bad += 1
        continue
    ok += 1
    f.spec, f.analyze()
    if f.courses * f.wales <= 64:
        f.path(samples_per_loop=4), f.curves(), f.mesh(samples_per_loop=4, sides=3)
print("done", ok, bad)
"""


def test_random_bad_specs_never_crash_the_interpreter(tmp_path):
    """Seeded random specs, good and bad, in a child interpreter: each must build a fabric or
    raise knitsim's ValueError, and the child must exit normally (no abort, no signal)."""
    seed = random.SystemRandom().randrange(1 << 30)
    script = tmp_path / "fuzz.py"
    script.write_text(FUZZ_CHILD)
    result = subprocess.run([sys.executable, str(script), str(seed), "150"], capture_output=True,
                            text=True, timeout=600)
    tail = result.stdout.strip().splitlines()[-3:]
    assert result.returncode == 0, f"seed {seed}: exit {result.returncode}; last: {tail}\n{result.stderr}"
    assert tail[-1].startswith("done"), tail
    ok, bad = map(int, tail[-1].split()[1:])
    assert ok > 0 and bad > 0, f"seed {seed}: {ok} built, {bad} refused"


# --- speed: the GIL ---------------------------------------------------------------------------


def test_long_calls_release_the_gil():
    """A Python thread keeps running while mesh() sweeps: with the GIL held it would stall for
    the whole call."""
    f = knitsim.Fabric(courses=100, wales=100)  # long enough to tell on an idle machine
    ticks: list[float] = []
    stop = threading.Event()

    def ticker():
        while not stop.is_set():
            ticks.append(time.perf_counter())
            time.sleep(0.001)

    thread = threading.Thread(target=ticker)
    thread.start()
    time.sleep(0.05)
    start = time.perf_counter()
    mesh = f.mesh(samples_per_loop=64, sides=16)
    duration = time.perf_counter() - start
    stop.set()
    thread.join()
    during = [t for t in ticks if start <= t <= start + duration]
    gaps = np.diff([start, *during, start + duration])
    assert mesh["positions"].shape[0] > 1_000_000
    assert duration > 0.1, "the call is too short to tell"
    assert gaps.max() < 0.5 * duration, f"ticker stalled {gaps.max():.3f} s of a {duration:.3f} s call"


# --- stubs and docstrings -------------------------------------------------------------------------


def test_stubs_name_what_the_module_has():
    package = pathlib.Path(knitsim.__file__).parent
    stub = ast.parse((package / "_knitsim.pyi").read_text())
    names = {n.name for n in stub.body if isinstance(n, (ast.FunctionDef, ast.ClassDef))}
    assert {"Fabric", "render", "renderer_description"} <= names
    fabric = next(n for n in stub.body if isinstance(n, ast.ClassDef) and n.name == "Fabric")
    methods = {n.name for n in fabric.body if isinstance(n, ast.FunctionDef)} - {"__init__"}
    public = {name for name in dir(knitsim.Fabric) if not name.startswith("__")}
    assert methods == public
    init = ast.parse((package / "__init__.pyi").read_text())
    exported = {a.asname for n in init.body if isinstance(n, ast.ImportFrom) for a in n.names}
    assert set(knitsim.__all__) <= exported
    for name in knitsim.__all__:
        assert getattr(knitsim, name) is not None
        doc = getattr(getattr(knitsim, name), "__doc__", None)
        assert name == "__version__" or (doc and doc.strip()), name
    for name in public:
        assert getattr(knitsim.Fabric, name).__doc__, name
    assert "loop_width" in knitsim.Fabric.__doc__ and "stitch_length" in knitsim.Fabric.__doc__


# --- knitout ------------------------------------------------------------------------------------


def test_from_knitout_is_the_cli_knitout(cli):
    program = os.path.join(os.path.dirname(__file__), "..", "data", "knitout", "ke-k-knitpurl.k")
    f = knitsim.Fabric.from_knitout(program, courses=4)
    header, rows = read_csv(cli.run("path", "--samples-per-loop", "8", spec={"knitout": program, "courses": 4}).stdout)
    np.testing.assert_array_equal(f.path(samples_per_loop=8)["xyz"], rows[:, 3:6])
    assert f.courses == 4
    with pytest.raises(knitsim.ChartError):
        knitsim.Fabric.from_knitout(os.path.join(os.path.dirname(__file__), "no-such-program.k"))
