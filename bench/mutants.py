"""The mutation run: does the test suite catch a wrong image?

Applies one deliberate fault at a time, each a one-line change a real bug could make, to a copy of the kernels
(or, for a host fault, of the clshade package), points clshade at the copy, runs a fast subset of the tests on
one device, and reports whether the subset failed on it ("killed") or passed ("SURVIVED").

    python bench/mutants.py                     # every fault
    python bench/mutants.py --list              # the faults and the bugs they stand for
    python bench/mutants.py --only NAME[,NAME]  # some of them
    python bench/mutants.py --subset "tests/test_equations.py -k point" --device 2

How the copy is used: kernel faults through the environment variable CLSHADE_KERNEL_DIR (clshade.device.kernel_dir
reads its sources from there); host faults by running pytest from the temporary directory, whose mutated clshade/
is then first on sys.path (and first on PYTHONPATH for any subprocess a test starts). A small pytest plugin records
in the child which clshade package and which kernel directory were really used, and the run stops if they are not
the copy's: a fault that was never applied must not pass for a survivor, nor a broken set-up for a kill.

Every fault's old text must occur exactly once in its file, checked before anything runs, so that the table
fails loudly instead of rotting silently when the code it mutates changes. The unmutated subset runs first: a
mutation run on a failing suite means nothing. Exits 0 when every fault is killed, 1 when some survive, 2 when the
run itself is broken.
"""
from __future__ import annotations

import argparse
import json
import os
import shlex
import shutil
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


@dataclass(frozen=True)
class Fault:
    name: str
    bug: str    # the real bug it stands for
    file: str   # relative to the repository root: kernels/... (a kernel fault) or clshade/... (a host fault)
    old: str    # exact text, found exactly once in the file
    new: str


# Each is effective in the path a default render takes (the specialized kernels, precise math, float32), unless
# its bug says otherwise.
FAULTS = [
    # -- the illumination equations (lighting.h: every method, specialized and generic kernels) -----------------
    Fault("ambient_x1.1", "the ambient term scaled by 1.1 (a wrong constant, a term counted 1.1 times)",
          "kernels/lighting.h",
          "vec3_lanes color = s->ambient;", "vec3_lanes color = scale3(s->ambient, (real)1.1);"),
    Fault("diffuse_x1.1", "the diffuse term scaled by 1.1",
          "kernels/lighting.h",
          "vec3_lanes term = mul3(scale3(s->kd, ln), uniform3(light->diffuse));",
          "vec3_lanes term = mul3(scale3(s->kd, ln * (real)1.1), uniform3(light->diffuse));"),
    Fault("exponent_plus_one", "the specular exponent off by one (x^(e+1) in the unrolled repeated squaring of "
          "the scenes' lowest integer exponent)",
          "kernels/lighting.h",
          "real_lanes result = power_of(x, SPEC_EXPONENT_1);",
          "real_lanes result = power_of(x, SPEC_EXPONENT_1 + 1);"),
    Fault("no_linear_attenuation", "the linear term b d of 1 / (a + b d + c d^2) dropped",
          "kernels/lighting.h",
          "real_lanes denom = (real)abc.x + d * ((real)abc.y + d * (real)abc.z);",
          "real_lanes denom = (real)abc.x + d * (d * (real)abc.z);"),
    Fault("halfway_unnormalized", "the Blinn-Phong halfway vector l + v used without normalizing it",
          "kernels/lighting.h",
          "specular_power(dot3(n, h) / h_len, s->exponent)", "specular_power(dot3(n, h), s->exponent)"),
    Fault("reflection_sign", "the Phong reflection vector with the wrong sign (l - 2 (l.n) n)",
          "kernels/lighting.h",
          "return sub3(scale3(n, 2 * ln), l);", "return sub3(l, scale3(n, 2 * ln));"),
    # -- shading (phong_shading.h, store.h, light.cl) ------------------------------------------------------------
    Fault("no_renormalize", "Phong shading's interpolated normals not renormalized (a misspelt build option)",
          "kernels/phong_shading.h",
          "#ifdef RENORMALIZE", "#ifdef RENORMALISE"),
    Fault("gouraud_unclamped", "Gouraud's vertex colours interpolated before clamping each to [0, 1]",
          "kernels/light.cl",
          "vec3_lanes color = clamp3(lit, 0, 1);", "vec3_lanes color = lit;"),
    Fault("flat_at_first_vertex", "flat shading lit at the triangle's first vertex instead of its centroid",
          "kernels/light.cl",
          "put3((vertices[f.x].position + vertices[f.y].position + vertices[f.z].position) / 3.0f, k, p.position);",
          "put3(vertices[f.x].position, k, p.position);"),
    Fault("uint8_truncates", "the 8-bit output truncated, its rounding (the 2^23 bias) removed",
          "kernels/store.h",
          "return WITH_LANES(as_int)(saturated + ROUNDING_BIAS) - as_int(ROUNDING_BIAS);",
          "return WITH_LANES(convert_int)(saturated);"),
    # -- rasterization (raster_tri.h, raster.cl, setup.cl, bin.h) -----------------------------------------------
    Fault("top_left_tie_flipped", "the top-left rule's tie flipped: a centre exactly on an edge goes to the "
          "bottom or right edge",
          "kernels/raster_tri.h",
          "e.bias = top_left ? 0 : -1;", "e.bias = top_left ? -1 : 0;"),
    Fault("depth_tie_reversed", "exact depth ties won by the higher triangle index",
          "kernels/raster.cl",
          "((z) < (best_z) || ((z) == (best_z) && ((tri) < (best_tri) ||",
          "((z) < (best_z) || ((z) == (best_z) && ((tri) > (best_tri) ||"),
    Fault("affine_interpolation", "barycentrics interpolated in screen space, not perspective-correct",
          "kernels/raster.cl",
          "chunk_float q0 = e0 * t->rt.inv_w.x, q1 = e1 * t->rt.inv_w.y, q2 = e2 * t->rt.inv_w.z;",
          "chunk_float q0 = e0, q1 = e1, q2 = e2;"),
    Fault("clipped_bary_swapped", "a clipped piece's second vertex given its third's barycentrics",
          "kernels/setup.cl",
          "out->piece_barys[used].vertex[1] = poly.bary[a];", "out->piece_barys[used].vertex[1] = poly.bary[b];"),
    Fault("tile_border_off_by_one", "a large triangle's tile test stops one pixel column short of the tile's "
          "right border",
          "kernels/bin.h",
          "x1 = SAMPLE_POINT(tx * TILE_W + TILE_W - 1, SAMPLE_HI);",
          "x1 = SAMPLE_POINT(tx * TILE_W + TILE_W - 2, SAMPLE_HI);"),
    Fault("block_span_from_extent", "a small triangle's tiles counted from its width, not from the tiles its "
          "first and last pixels fall in (a tile border crossed by a narrow triangle is missed)",
          "kernels/bin.h",
          "int wide = pixels.z / TILE_W - tx, tall = pixels.w / TILE_H - ty;",
          "int wide = (pixels.z - pixels.x) / TILE_W, tall = (pixels.w - pixels.y) / TILE_H;"),
    Fault("cull_inverted", "back-face culling removes the front faces",
          "kernels/setup.cl",
          "#define CULLED(area2) ((area2) > 0)", "#define CULLED(area2) ((area2) < 0)"),
    # -- anti-aliasing (samples.h, shade.h, resolve.h) -----------------------------------------------------------
    Fault("four_samples_on_a_regular_grid", "4 samples on the regular 2 x 2 grid's columns, not the rotated grid's",
          "kernels/samples.h",
          "__constant int SAMPLE_X[SAMPLES] = {96, 224, 32, 160};",
          "__constant int SAMPLE_X[SAMPLES] = {96, 224, 96, 224};"),
    Fault("multisample_share_per_triangle", "multisampling counts each triangle of a pixel once, whatever share of "
          "its samples it covers",
          "kernels/resolve.h",
          "share[k] = has ? (float)group_count[g][k] / SAMPLES : 0.0f;",
          "share[k] = has ? 1.0f / groups[k] : 0.0f;"),
    # -- per-pixel outputs and cameras (outputs.h, lighting.h) --------------------------------------------------
    Fault("output_bary_swapped", "the barycentrics output's b1 and b2 swapped",
          "kernels/outputs.h",
          "bary = (float3)(1.0f - b1 - b2, b1, b2);", "bary = (float3)(1.0f - b1 - b2, b2, b1);"),
    Fault("output_normal_unit_length_lost", "the normal output's interpolated normal not renormalized",
          "kernels/outputs.h",
          "normal = len > 0.0f ? blended / len : face_n.xyz;", "normal = len > 0.0f ? blended : face_n.xyz;"),
    Fault("ortho_view_per_point", "an orthographic camera lit with each point's direction to the eye, as a "
          "perspective camera is (a misspelt build option)",
          "kernels/lighting.h",
          "#if !defined(NO_SPECULAR) && defined(ORTHOGRAPHIC)", "#if !defined(NO_SPECULAR) && defined(ORTHOGRAPHIK)"),
    Fault("position_output_eye_low_dropped", "the position output given the eye rounded to float32 (its low part "
          "dropped), so that a scene far from the origin loses its precision",
          "kernels/outputs.h",
          "position = (relative + in->eye_low.xyz) + in->eye_high.xyz;", "position = relative + in->eye_high.xyz;"),
    # -- the host (clshade/) ---------------------------------------------------------------------------------
    Fault("normal_matrix_transposed", "normals transformed by the inverse, not the inverse transpose, of the "
          "model matrix",
          "clshade/transforms.py",
          "return np.linalg.inv(model[:3, :3]).T", "return np.linalg.inv(model[:3, :3])"),
    Fault("mirror_cull_inverted", "a mirroring model matrix (negative determinant) reverses the triangles' "
          "winding, as glTF's node rule does for a mesh file: back-face culling then removes its front faces",
          "clshade/packing.py",
          "face[:, :3] = mesh.faces + base",
          "face[:, :3] = (mesh.faces[:, ::-1] if np.linalg.det(mesh.matrix[:3, :3]) < 0 else mesh.faces) + base"),
    Fault("light_not_eye_relative", "point lights' positions not made eye-relative like the vertices' (the "
          "eye's offset dropped)",
          "clshade/packing.py",
          "offset = np.asarray(light.position, dtype=np.float64) - eye",
          "offset = np.asarray(light.position, dtype=np.float64)"),
    Fault("opencv_half_pixel", "OpenCV's principal point taken as a pixel's corner, not its centre (half a pixel "
          "off)",
          "clshade/transforms.py",
          "[2.0 * fx / width, 0.0, 1.0 - 2.0 * (cx + 0.5) / width, 0.0],",
          "[2.0 * fx / width, 0.0, 1.0 - 2.0 * cx / width, 0.0],"),
]

# The fast subset, quickest and most telling first (-x stops a killed fault at its first failure): hand-computed
# pixels, the raster rules, the guards written for this run, many meshes under every kind of matrix, coverage
# against the reference rasterizer, every method, model and light rig against the reference, then the camera
# forms, the per-pixel outputs and the anti-aliased samples against it. About three minutes unmutated on one
# device of a 2-core machine (kernels cached); test_extremes (650 runs per device) is left out: no fault needs it.
SUBSET = ["tests/test_equations.py", "tests/test_raster.py", "tests/test_fault_guards.py",
          "tests/test_many_meshes.py", "tests/test_watertight.py", "tests/test_against_reference.py",
          "tests/test_cameras.py", "tests/test_outputs.py", "tests/test_samples.py"]

# Loaded into the child pytest: records what it really imports, for the runner to check.
PROBE = '''
import json, os

def pytest_configure(config):
    import clshade
    from clshade.device import kernel_dir
    with open(os.environ["MUTANTS_PROBE_OUT"], "w") as out:
        json.dump({"package": os.path.dirname(os.path.realpath(clshade.__file__)),
                   "kernels": os.path.realpath(str(kernel_dir()))}, out)
'''


class RunBroken(Exception):
    """The fault table no longer fits the code: the run would test nothing."""


def check_faults(faults: list[Fault]) -> None:
    """Every fault's old text occurs exactly once in its file, and no two faults share a name."""
    problems = []
    if len({fault.name for fault in faults}) != len(faults):
        problems.append("two faults share a name")
    for fault in faults:
        if not fault.file.startswith(("kernels/", "clshade/")):
            problems.append(f"{fault.name}: {fault.file} is neither in kernels/ nor in clshade/")
            continue
        text = (ROOT / fault.file).read_text()
        count = text.count(fault.old)
        if count != 1:
            problems.append(f"{fault.name}: {fault.file} holds its old text {count} times, not once: {fault.old!r}")
        if "\n" in fault.old or "\n" in fault.new:
            problems.append(f"{fault.name}: not a one-line change")
    if problems:
        raise RunBroken("the fault table no longer fits the code:\n  " + "\n  ".join(problems))


def snapshot_tests(into: Path) -> None:
    """A copy of tests/ (and the pytest configuration) that the baseline and every fault run, so that the run
    holds every fault to one version of the tests while people edit them."""
    shutil.copytree(ROOT / "tests", into / "tests", ignore=shutil.ignore_patterns("__pycache__", "*.pyc"))
    shutil.copy2(ROOT / "pyproject.toml", into / "pyproject.toml")


def subset_args(subset: list[str], tests: Path) -> list[str]:
    """The subset's arguments with its paths (and node ids) made absolute in the snapshot: pytest runs from
    elsewhere."""
    args = []
    for arg in subset:
        path = arg.split("::", 1)[0]
        args.append(str(tests / arg) if not arg.startswith("-") and (tests / path).exists() else arg)
    return args


@dataclass
class Outcome:
    status: str        # "killed", "SURVIVED" or "BROKEN"
    detail: str        # the first failing test, or why
    seconds: float
    output: str


def run_subset(fault: Fault | None, subset: list[str], tests: Path, timeout: float, device: str | None) -> Outcome:
    """Runs the subset of the tests snapshot in `tests` against a copy of the kernels (and, for a host fault, of
    the package) with the fault applied; fault None: the unmutated copy."""
    with tempfile.TemporaryDirectory(prefix="clshade-mutant-") as tmp:
        work = Path(tmp)
        ignore = shutil.ignore_patterns("__pycache__", "*.pyc")
        shutil.copytree(ROOT / "kernels", work / "kernels", ignore=ignore)
        host = fault is not None and fault.file.startswith("clshade/")
        if host:
            shutil.copytree(ROOT / "clshade", work / "clshade", ignore=ignore)
        if fault is not None:
            target = work / fault.file
            target.write_text(target.read_text().replace(fault.old, fault.new, 1))
        (work / "_mutants_probe.py").write_text(PROBE)
        probe_out = work / "probe.json"
        env = dict(os.environ)
        env.update(CLSHADE_KERNEL_DIR=str(work / "kernels"), CLSHADE_TEST_ONE_DEVICE="1",
                   MUTANTS_PROBE_OUT=str(probe_out), PYTHONDONTWRITEBYTECODE="1",
                   # the package copy (when there is one) first, then the tests' snapshot, for their imports
                   PYTHONPATH=os.pathsep.join([str(work)] * host + [str(tests)] +
                                              [p for p in [os.environ.get("PYTHONPATH")] if p]))
        if device is not None:
            env["CLSHADE_DEVICE"] = device
        command = [sys.executable, "-m", "pytest", "-x", "-q", "-p", "no:cacheprovider", "-p", "_mutants_probe",
                   "--rootdir", str(tests), *subset_args(subset, tests)]
        start = time.perf_counter()
        try:
            # run from the copy's directory: `python -m pytest` puts the working directory first on sys.path,
            # so its clshade/ shadows the editable install
            done = subprocess.run(command, cwd=work, env=env, capture_output=True, text=True, timeout=timeout)
        except subprocess.TimeoutExpired as expired:
            # a hang is a failure the suite shows too (as mutation tools count it), once the copy was in use
            output = expired.stdout.decode(errors="replace") if isinstance(expired.stdout, bytes) \
                else expired.stdout or ""
            seconds = time.perf_counter() - start
            problem = copy_not_used(probe_out, work, host)
            return Outcome("BROKEN", problem, seconds, output) if problem else \
                Outcome("killed", f"(timed out after {timeout:.0f} s)", seconds, output)
        seconds = time.perf_counter() - start
        output = done.stdout + done.stderr
        problem = copy_not_used(probe_out, work, host)
        if problem:
            return Outcome("BROKEN", problem, seconds, output)
    if done.returncode == 0:
        return Outcome("SURVIVED", "the whole subset passed", seconds, output)
    failed = [line for line in output.splitlines() if line.startswith(("FAILED ", "ERROR "))]
    if done.returncode in (1, 2) and failed:
        first = failed[0].split(" ", 1)[1].split(" - ", 1)[0]   # "FAILED <id> - <message>"
        return Outcome("killed", reported_test_id(first, work, tests), seconds, output)
    return Outcome("BROKEN", f"pytest exited {done.returncode}", seconds, output)


def copy_not_used(probe_out: Path, work: Path, host: bool) -> str:
    """Why the child did not run on the copy in `work` (its kernels; for a host fault its package), by the
    probe's record; "" when it did."""
    if not probe_out.exists():
        return "pytest did not start (no probe record)"
    used = json.loads(probe_out.read_text())
    if Path(used["kernels"]) != (work / "kernels").resolve():
        return f"kernels came from {used['kernels']}, not the copy"
    if host and Path(used["package"]) != (work / "clshade").resolve():
        return f"clshade came from {used['package']}, not the copy"
    return ""


def reported_test_id(reported: str, work: Path, tests: Path) -> str:
    """A test id as pytest reports it from the copy's directory, relative to the tests' snapshot instead (as
    it would read in the repository)."""
    path, sep, rest = reported.partition("::")
    return os.path.relpath(os.path.normpath(work / path), tests) + sep + rest


def tail(text: str, lines: int = 40) -> str:
    return "\n".join(text.splitlines()[-lines:])


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--list", action="store_true", help="print the faults and exit")
    parser.add_argument("--only", action="append", metavar="NAME",
                        help="run only these faults (repeatable, or comma-separated)")
    parser.add_argument("--subset", help=f"pytest arguments to run instead of: {' '.join(SUBSET)}")
    parser.add_argument("--device", help="CLSHADE_DEVICE for the tests (default: clshade's default rule, "
                                         "Debian's PoCL where installed)")
    parser.add_argument("--timeout", type=float, default=600.0, help="seconds per fault (default 600)")
    parser.add_argument("--no-baseline", action="store_true", help="skip the unmutated run (when it just passed)")
    args = parser.parse_args()

    try:
        check_faults(FAULTS)
    except RunBroken as broken:
        print(f"mutants: {broken}", file=sys.stderr)
        return 2
    if args.list:
        width = max(len(fault.name) for fault in FAULTS)
        for fault in FAULTS:
            print(f"{fault.name:<{width}}  {fault.file:<22}  {fault.bug}")
        return 0
    faults = FAULTS
    if args.only:
        names = [name for value in args.only for name in value.split(",") if name]
        unknown = sorted(set(names) - {fault.name for fault in FAULTS})
        if unknown:
            print(f"mutants: no such fault: {', '.join(unknown)} (see --list)", file=sys.stderr)
            return 2
        faults = [fault for fault in FAULTS if fault.name in names]
    if args.subset:
        subset = shlex.split(args.subset)
    else:   # the default names a file that a checkout may not have yet
        subset = [arg for arg in SUBSET if (ROOT / arg).exists()]
    print(f"subset: {shlex.join(subset)}", flush=True)

    with tempfile.TemporaryDirectory(prefix="clshade-mutants-tests-") as snapshot:
        snapshot_tests(Path(snapshot))
        return mutation_run(faults, subset, Path(snapshot), args)


def mutation_run(faults: list[Fault], subset: list[str], tests: Path, args: argparse.Namespace) -> int:
    started = time.perf_counter()
    if args.device is None:
        # chosen once, on the unmutated code: a mutant's tests must neither probe the devices with broken kernels
        # nor run on another device than the baseline's
        from clshade.device_choice import choose_device
        args.device = str(choose_device().index)
    if not args.no_baseline:
        baseline = run_subset(None, subset, tests, args.timeout, args.device)
        if baseline.status != "SURVIVED":
            print(f"mutants: the unmutated subset does not pass ({baseline.detail}, {baseline.seconds:.0f} s): "
                  f"a mutation run on a failing suite means nothing\n{tail(baseline.output)}", file=sys.stderr)
            return 2
        print(f"baseline: the unmutated subset passes ({baseline.seconds:.0f} s)", flush=True)

    width = max(len(fault.name) for fault in faults)
    killed = 0
    for fault in faults:
        outcome = run_subset(fault, subset, tests, args.timeout, args.device)
        if outcome.status == "BROKEN":
            print(f"mutants: {fault.name}: the run is broken: {outcome.detail}\n{tail(outcome.output)}",
                  file=sys.stderr)
            return 2
        killed += outcome.status == "killed"
        print(f"{outcome.status:<8}  {fault.name:<{width}}  {outcome.detail}  ({outcome.seconds:.0f} s)", flush=True)
    print(f"mutation run: {time.perf_counter() - started:.0f} s")
    print(f"killed {killed} of {len(faults)}")
    return 0 if killed == len(faults) else 1

if __name__ == "__main__":
    sys.exit(main())
