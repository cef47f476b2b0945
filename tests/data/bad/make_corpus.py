#!/usr/bin/env python3
"""Writes the bad-input corpus: one input file per case under tests/data/bad/<group>/, and
tests/data/bad/cases.json, the table that tests/cli/check_bad_inputs.py replays.

Each case: the command (arguments; {case} is the case's file, {dir} this folder, {out} a fresh
output path in a scratch folder), what the scratch folder holds before (`setup`), the expected
exit code and a regular expression that one line of stderr must match. The rule every case
checks besides: no "internal error", no crash, at most one line per problem, and no output left
behind (the output path unchanged, no partial folders).

Run it after changing a case (python3 tests/data/bad/make_corpus.py); the files are tracked.
"""
import copy
import json
import pathlib

HERE = pathlib.Path(__file__).resolve().parent

GOOD = {
    "sample": {"hex": {"nx": 8, "ny": 8, "radius": 1e-4}},
    "material": {"kn": 1e10, "kt_over_kn": 0.5, "rho_p": 2000},
    "initial": {"displacement": [{"pulse": {"component": "y", "amplitude": 1e-7,
                                            "wavelength": 1.2e-3}}]},
    "time": {"steps": 50},
    "probes": {"particles": [0, 5]},
}
WAVE = {
    "sample": {"random": {"rmin": 1.003e-4, "rmax": 1.449e-4, "lx": 0.012, "ly": 0.0015,
                          "porosity": 0.1013, "seed": 3}},
    "material": {"kn": 1e10, "kt_over_kn": 0.5, "rho_p": 2000},
    "initial": {"displacement": [{"pulse": {"component": "y", "amplitude": 1e-5,
                                            "wavelength": 0.004, "x_start": 0}}]},
    "boundary": {"fixed_edges": ["right"]},
    "time": {"duration": 1e-5},
    "wave": {"pairs": 2},
}
DDEM = {"model": "ddem", "kn": 1e10, "kt_over_kn": 0.5, "rho_p": 2000, "kn_over_ep": 1,
        "nu_p": 0.3}
SAMPLE = {
    "box": {"xlo": 0, "xhi": 1e-3, "ylo": 0, "yhi": 1e-3, "periodic_x": False,
            "periodic_y": False},
    "particles": [[2e-4, 5e-4, 1e-4], [4e-4, 5e-4, 1e-4], [6e-4, 5e-4, 1e-4]],
    "bonds": [[0, 1], [1, 2]],
    "bond_r0": [2e-4, 2e-4],
    "bond_yimage": [0, 0],
    "fixed": [],
}
STUDY = {
    "experiment": "elastic",
    "sample": {"random_cell": {"rmin": 1.003e-4, "rmax": 1.449e-4, "n_particles": 60}},
    "material": {"kn": 1e10},
    "axes": {"kt_over_kn": [0.5]},
}

cases = []


def patch(base, path, value):
    """A copy of `base` with the value at `path` ("a/b/0/c") set (deleted for DELETE)."""
    doc = copy.deepcopy(base)
    keys = path.split("/")
    node = doc
    for k in keys[:-1]:
        node = node[int(k)] if isinstance(node, list) else node.setdefault(k, {})
    last = keys[-1]
    if value is DELETE:
        if isinstance(node, list):
            del node[int(last)]
        else:
            del node[last]
    elif isinstance(node, list):
        node[int(last)] = value
    else:
        node[last] = value
    return doc


DELETE = object()


def add(group, name, content, args, exit_code, pattern, setup=None, raw=False, extra=None):
    """content: a JSON document (written as JSON) or, with raw, the file's exact text; None: no
    file (the command names other things)."""
    case = {"name": f"{group}/{name}", "args": args, "exit": exit_code, "stderr": pattern}
    if content is not None:
        path = HERE / group / name
        path.parent.mkdir(parents=True, exist_ok=True)
        text = content if raw else json.dumps(content, indent=1) + "\n"
        path.write_text(text)
        case["file"] = f"{group}/{name}"
    if extra:
        for fname, doc in extra.items():
            p = HERE / group / fname
            p.write_text(json.dumps(doc, indent=1) + "\n")
    if setup:
        case["setup"] = setup
    cases.append(case)


RUN = ["run", "-q", "{case}", "-o", "{out}"]
SCENE_RULE = r"^{case}: /"  # "FILE: /json/pointer ..."

# --- scenes: syntax and structure -----------------------------------------------------------
add("scene", "empty.json", "", RUN, 2, r"{case}:.*(empty|syntax|unexpected)", raw=True)
add("scene", "syntax-brace.json", '{"sample": {"hex": {"nx": 8}', RUN, 2, r"{case}:\d+:\d+: syntax error", raw=True)
add("scene", "trailing-comma.json", '{"time": {"steps": 5},}', RUN, 2, r"{case}:\d+:\d+: syntax error", raw=True)
add("scene", "comment.json", '// a comment\n{}', RUN, 2, r"{case}:\d+:\d+: syntax error", raw=True)
add("scene", "number-overflow.json", '{"time": {"steps": 1e400}}', RUN, 2, r"{case}:\d+:\d+:", raw=True)
add("scene", "nan-literal.json", '{"time": {"steps": NaN}}', RUN, 2, r"{case}:\d+:\d+: syntax error", raw=True)
add("scene", "top-array.json", [1, 2], RUN, 2, SCENE_RULE + r"|{case}: .*object")
add("scene", "top-string.json", "scene", RUN, 2, r"{case}: .*object")
add("scene", "empty-object.json", {}, RUN, 2, r"{case}: .*(sample|required)")
add("scene", "unknown-key.json", patch(GOOD, "colour", "red"), RUN, 2, r"{case}: /colour")
add("scene", "misspelt-material-key.json", patch(GOOD, "material/rho", 2000), RUN, 2, r"{case}: /material")
add("scene", "no-sample.json", patch(GOOD, "sample", DELETE), RUN, 2, r"{case}: .*sample")
add("scene", "no-material.json", patch(GOOD, "material", DELETE), RUN, 2, r"{case}: .*material")
add("scene", "no-time.json", patch(GOOD, "time", DELETE), RUN, 2, r"{case}: .*time")
add("scene", "steps-and-duration.json", patch(GOOD, "time/duration", 1e-6), RUN, 2, r"{case}: /time")
add("scene", "sample-two-sources.json", patch(GOOD, "sample/random", WAVE["sample"]["random"]), RUN, 2, r"{case}: /sample")
add("scene", "null-kn.json", patch(GOOD, "material/kn", None), RUN, 2, r"{case}: /material/kn")
add("scene", "string-kn.json", patch(GOOD, "material/kn", "1e10"), RUN, 2, r"{case}: /material/kn")
add("scene", "bool-steps.json", patch(GOOD, "time/steps", True), RUN, 2, r"{case}: /time/steps")
add("scene", "fractional-steps.json", patch(GOOD, "time/steps", 10.5), RUN, 2, r"{case}: /time/steps")
add("scene", "deep-nesting.json", "[" * 100000 + "]" * 100000, RUN, 2, r"{case}", raw=True)
add("scene", "key-with-newline.json", patch(GOOD, "material/kt_over_k\n", 0.5), RUN, 2,
    r"{case}: /material/kt_over_k\\n = 0\.5: unknown key")  # found by the fuzzer: one line, escaped
add("scene", "binary-junk.json", "\x00\x01\x02\xff", RUN, 2, r"{case}", raw=True)

# --- scenes: ranges ---------------------------------------------------------------------------
add("scene", "negative-kn.json", patch(GOOD, "material/kn", -1), RUN, 2, r"{case}: /material/kn = -1")
add("scene", "zero-kn.json", patch(GOOD, "material/kn", 0), RUN, 2, r"{case}: /material/kn = 0")
add("scene", "negative-kt.json", patch(GOOD, "material/kt_over_kn", -0.5), RUN, 2, r"{case}: /material/kt_over_kn")
add("scene", "zero-density.json", patch(GOOD, "material/rho_p", 0), RUN, 2, r"{case}: /material/rho_p")
add("scene", "zero-thickness.json", patch(GOOD, "material/thickness", 0), RUN, 2, r"{case}: /material/thickness")
add("scene", "safety-above-one.json", patch(GOOD, "time/safety", 1.5), RUN, 2, r"{case}: /time/safety = 1.5")
add("scene", "safety-underflows.json", patch(GOOD, "time/safety", 5e-324), RUN, 2, r"{case}: /time/safety = .*gives dt = .* x dt_cr = 0 s")
add("scene", "negative-dt.json", patch(GOOD, "time/dt", -1e-9), RUN, 2, r"{case}: /time/dt")
add("scene", "dt-above-critical.json", patch(GOOD, "time/dt", 1e-3), RUN, 2, r"{case}: /time/dt = 0.001: above the critical")
add("scene", "model-misspelt.json", patch(GOOD, "material/model", "ddme"), RUN, 2, r"{case}: /material/model")
add("scene", "ddem-nu-above-half.json", patch(patch(GOOD, "material", DDEM), "material/nu_p", 0.6), RUN, 2, r"{case}: /material/nu_p")
add("scene", "ddem-without-nu.json", patch(patch(GOOD, "material", DDEM), "material/nu_p", DELETE), RUN, 2, r"{case}: /material")
add("scene", "ddem-scheme-misspelt.json", patch(patch(GOOD, "material", DDEM), "material/strain_scheme", "jacobi"), RUN, 2, r"{case}: /material/strain_scheme")
add("scene", "dem-with-nu.json", patch(GOOD, "material/nu_p", 0.3), RUN, 2, r"{case}: /material")
# A lagged scheme's probes start from DEM's step: when that is 0, the refusal is DEM's, not a probe at dt = 0.
add("scene", "ddem-stiffness-over-mass-overflow.json", patch(patch(GOOD, "material", DDEM), "material/rho_p", 1e-300), RUN, 2,
    r"{case}: /material/kn = 1e\+10: the critical time step dt_cr = 0 s")
add("scene", "relaxation-two.json", patch(patch(GOOD, "material", DDEM), "material/relaxation", 2), RUN, 2, r"{case}: /material/relaxation")
add("scene", "steps-2p63.json", patch(GOOD, "time/steps", 2**63), RUN, 2, r"{case}: /time/steps")
add("scene", "steps-above-limit.json", patch(GOOD, "time/steps", 10**12), RUN, 2, r"{case}: /time/steps = 1000000000000")
add("scene", "duration-too-long.json", patch(patch(GOOD, "time/steps", DELETE), "time/duration", 1e9), RUN, 2, r"{case}: /time/duration = 1e\+09: .* steps")
add("scene", "negative-duration.json", patch(patch(GOOD, "time/steps", DELETE), "time/duration", -1), RUN, 2, r"{case}: /time/duration")
add("scene", "probe-id-2p32.json", patch(GOOD, "probes/particles", [2**32]), RUN, 2, r"{case}: /probes/particles/0 = 4294967296")
add("scene", "probe-id-out-of-range.json", patch(GOOD, "probes/particles", [64]), RUN, 2, r"{case}: /probes/particles/0 = 64")
add("scene", "probe-near-1e308.json", patch(GOOD, "probes", {"near": [[1e-4, 1e-4], [1e308, -1e308]]}), RUN, 2, r"{case}: /probes/near/1 = \[1e\+308, -1e\+308\]: outside the sample's box")
add("scene", "probe-id-negative.json", patch(GOOD, "probes/particles", [-1]), RUN, 2, r"{case}: /probes/particles/0 = -1")
add("scene", "probe-every-zero.json", patch(GOOD, "probes/every", 0), RUN, 2, r"{case}: /probes/every = 0")
add("scene", "probe-every-1e30.json", patch(GOOD, "probes/every", 1e30), RUN, 2, r"{case}: /probes/every")
add("scene", "energy-every-1e30.json", patch(GOOD, "outputs", {"energy_every": 1e30}), RUN, 2, r"{case}: /outputs/energy_every")
add("scene", "probe-history-too-large.json", patch(patch(GOOD, "time/steps", 10**9), "probes/particles", list(range(64))), RUN, 2, r"{case}: /probes/every = 1: the run would record .* bytes of histories \(64 probes over 1000000000 steps\); at most")
add("scene", "energy-history-too-large.json", patch(patch(patch(GOOD, "time/steps", 10**10), "probes", DELETE), "outputs", {"energy_every": 1}), RUN, 2, r"{case}: /outputs/energy_every = 1: the run would record")
add("scene", "snapshot-1e12.json", patch(GOOD, "outputs", {"snapshots": [1e12]}), RUN, 2, r"{case}: /outputs/snapshots/0 = 1e\+12")
add("scene", "snapshot-negative.json", patch(GOOD, "outputs", {"snapshots": [-1]}), RUN, 2, r"{case}: /outputs/snapshots/0")
add("scene", "hex-nx-2p32p3.json", patch(GOOD, "sample/hex/nx", 2**32 + 3), RUN, 2, r"{case}: /sample/hex/nx = 4294967299")
add("scene", "hex-too-many.json", patch(GOOD, "sample/hex", {"nx": 10000, "ny": 10000, "radius": 1e-4}), RUN, 2, r"{case}: .*more than the 50000000 particles")
add("scene", "hex-ny-odd.json", patch(GOOD, "sample/hex/ny", 7), RUN, 2, r"{case}: .*ny = 7")
add("scene", "hex-zero-radius.json", patch(GOOD, "sample/hex/radius", 0), RUN, 2, r"{case}: /sample/hex/radius")
add("scene", "tile-huge.json", patch(GOOD, "sample/tile", [1000, 1000]), RUN, 2, r"{case}: .*tile.*more than")
add("scene", "tile-1e6.json", patch(GOOD, "sample/tile", [1000000, 1]), RUN, 2, r"{case}: /sample/tile/0")
add("scene", "tile-zero.json", patch(GOOD, "sample/tile", [0, 1]), RUN, 2, r"{case}: /sample/tile/0 = 0")
add("scene", "random-rmax-below-rmin.json", patch(WAVE, "sample/random/rmax", 5e-5), RUN, 2, r"{case}: .*rmax")
add("scene", "random-porosity-one.json", patch(WAVE, "sample/random/porosity", 1), RUN, 2, r"{case}: /sample/random/porosity = 1")
add("scene", "random-too-many.json", patch(patch(WAVE, "sample/random/lx", 100.0), "sample/random/ly", 100.0), RUN, 2, r"{case}: .*more than the 50000000 particles")
add("scene", "random-seed-negative.json", patch(WAVE, "sample/random/seed", -1), RUN, 2, r"{case}: /sample/random/seed = -1")
add("scene", "pulse-component-z.json", patch(GOOD, "initial/displacement/0/pulse/component", "z"), RUN, 2, r"{case}: /initial/displacement/0/pulse/component")
add("scene", "fixed-edge-misspelt.json", patch(GOOD, "boundary", {"fixed_edges": ["middle"]}), RUN, 2, r"{case}: /boundary/fixed_edges/0")
# Parseable but meaningless physics: an edge along a periodic axis; bonds torn by the initial field
# (an error), or strained beyond the linear regime (a warning, the run goes on).
add("scene", "fixed-edge-on-periodic.json", patch(GOOD, "boundary", {"fixed_edges": ["left"]}), RUN, 2,
    r"{case}: /boundary/fixed_edges/0 = \"left\": the sample is periodic in x, so it has no left edge")
add("scene", "fixed-edge-bottom-on-strip.json", patch(WAVE, "boundary/fixed_edges", ["right", "bottom"]), RUN, 2,
    r"{case}: /boundary/fixed_edges/1 = \"bottom\": the sample is periodic in y")
add("scene", "amplitude-tears-bonds.json", patch(GOOD, "initial/displacement/0/pulse/amplitude", 1e-4), RUN, 2,
    r"{case}: /initial: the initial fields strain bond \d+ .* by 0\.9\d*: more than 0\.5")
add("scene", "amplitude-nonlinear-warning.json", patch(GOOD, "initial/displacement/0/pulse/amplitude", 1e-5), RUN, 0,
    r"{case}: warning: /initial: the initial fields strain bond \d+ .* more than 0\.01: with finite kinematics")
# A sample file that cannot be read: one line that names the file naming it, the pointer and
# the sample file's resolved path.
add("scene", "sample-file-missing.json", patch(GOOD, "sample", {"file": "no-such-sample.json"}), RUN, 2,
    r'{case}: /sample/file = "no-such-sample.json": {dir}/no-such-sample.json: cannot open: No such file')
add("scene", "sample-file-folder.json", patch(GOOD, "sample", {"file": "."}), RUN, 2,
    r'{case}: /sample/file = ".": {dir}/?: not a regular file')
add("scene", "sample-file-dev-zero.json", patch(GOOD, "sample", {"file": "/dev/zero"}), RUN, 2,
    r'{case}: /sample/file = "/dev/zero": /dev/zero: not a regular file')
# A regular file whose read fails (EIO: the page at address 0 is not mapped).
add("scene", "sample-file-unreadable.json", patch(GOOD, "sample", {"file": "/proc/self/mem"}), RUN, 2,
    r'{case}: /sample/file = "/proc/self/mem": /proc/self/mem: cannot read')
add("scene", "sample-file-empty-name.json", patch(GOOD, "sample", {"file": ""}), RUN, 2, r"{case}: /sample/file")

# --- waves -------------------------------------------------------------------------------------
add("wave", "pairs-1e9.json", patch(WAVE, "wave/pairs", 10**9), RUN, 2, r"{case}: /wave/pairs = 1000000000")
add("wave", "periodic-sample.json", patch(GOOD, "wave", {"pairs": 2}), RUN, 2, r"{case}: .*(strip|walled|periodic)")
add("wave", "no-pulse.json", patch(WAVE, "initial", DELETE), RUN, 2, r"{case}: .*pulse")
add("wave", "zero-amplitude.json", patch(WAVE, "initial/displacement/0/pulse/amplitude", 0), RUN, 2, r"{case}: .*amplitude")
add("wave", "receivers-outside.json", patch(WAVE, "wave/x_min", 1.0), RUN, 2, r"{case}: .*(x_min|receiver)")
add("wave", "too-short.json", patch(WAVE, "time/duration", 1e-9), RUN, 2, r"{case}: .*(short|duration|receiver|signal|arriv)")

# --- sample files ----------------------------------------------------------------------------
SREF = patch(GOOD, "sample", {"file": "sample.json"})


def sample_case(name, sample, pattern, raw=False):
    """A scene naming sample file `name` (written beside it)."""
    scene = patch(GOOD, "sample", {"file": name})
    scene = patch(scene, "probes", {"particles": [0]})
    p = HERE / "sample" / name
    p.parent.mkdir(parents=True, exist_ok=True)
    p.write_text(sample if raw else json.dumps(sample, indent=1) + "\n")
    add("sample", "scene-" + name, scene, RUN, 2, pattern)


sample_case("no-particles-with-bonds.json", patch(SAMPLE, "particles", DELETE), r"no-particles-with-bonds.json: .*particles")
sample_case("empty-particles.json", patch(patch(patch(patch(SAMPLE, "particles", []), "bonds", []), "bond_r0", []), "bond_yimage", []), r"empty-particles.json: .*particle")
sample_case("negative-radius.json", patch(SAMPLE, "particles/1", [4e-4, 5e-4, -1e-4]), r"negative-radius.json: /particles/1")
sample_case("zero-radius.json", patch(SAMPLE, "particles/1", [4e-4, 5e-4, 0]), r"zero-radius.json: /particles/1")
sample_case("bond-out-of-range.json", patch(SAMPLE, "bonds/1", [1, 3]), r"bond-out-of-range.json: /bonds/1")
sample_case("bond-2p32.json", patch(SAMPLE, "bonds/1", [1, 2**32]), r"bond-2p32.json: /bonds/1")
sample_case("self-bond.json", patch(SAMPLE, "bonds/1", [1, 1]), r"self-bond.json: /bonds/1")
sample_case("duplicate-bond.json", patch(patch(SAMPLE, "bonds", [[0, 1], [1, 0]]), "bond_r0", [2e-4, 2e-4]), r"duplicate-bond.json: /bonds")
sample_case("particle-two-numbers.json", patch(SAMPLE, "particles/0", [2e-4, 5e-4]), r"particle-two-numbers.json: /particles/0")
sample_case("particle-string.json", patch(SAMPLE, "particles/0", "disc"), r"particle-string.json: /particles/0")
sample_case("box-inverted.json", patch(SAMPLE, "box/xhi", -1e-3), r"box-inverted.json: /box")
sample_case("box-missing.json", patch(SAMPLE, "box", DELETE), r"box-missing.json: .*box")
sample_case("particle-outside-box.json", patch(SAMPLE, "particles/2", [6e-3, 5e-4, 1e-4]), r"particle-outside-box.json: /particles/2")
sample_case("coincident-discs.json", patch(SAMPLE, "particles/1", [2e-4, 5e-4, 1e-4]), r"coincident-discs.json: .*(coincident|same|overlap|distance)")
sample_case("bond-without-contact.json", patch(patch(SAMPLE, "particles/2", [9e-4, 5e-4, 1e-4]), "bonds", [[0, 1], [0, 2]]), r"bond-without-contact.json: /bond_r0/1 = 0.0002: must equal the reference centre distance")
sample_case("top-array.json", [1, 2, 3], r"top-array.json: .*object")
sample_case("syntax.json", '{"box": ', r"syntax.json:\d+:\d+: syntax error", raw=True)
sample_case("unknown-key.json", patch(SAMPLE, "colours", [1]), r"unknown-key.json: /colours")

# --- output safety (nothing someone else wrote is replaced or deleted) --------------------------
add("output", "to-existing-file.json", GOOD, RUN, 2, r"{out}: exists and is not a folder", setup="out-is-file")
add("output", "to-foreign-folder.json", GOOD, RUN, 2, r"{out}: exists and was not written by ddem", setup="out-is-foreign-folder")
add("output", "to-scene-itself.json", GOOD, ["run", "-q", "{case}", "-o", "{case}"], 2, r"{case}: exists and is not a folder")
add("output", "to-scene-folder.json", GOOD, ["run", "-q", "{case}", "-o", "{dir}/output"], 2, r"{dir}/output: exists and was not written by ddem")
add("output", "under-a-file.json", GOOD, ["run", "-q", "{case}", "-o", "{case}/sub"], 2, r"{case}/sub: .*not a folder")
add("output", "missing-parent.json", GOOD, ["run", "-q", "{case}", "-o", "{out}/a/b"], 2, r"{out}/a/b: its folder .* does not exist")
add("output", "dot.json", GOOD, ["run", "-q", "{case}", "-o", "."], 2, r"^\.: ")
add("output", "name-too-long.json", GOOD, ["run", "-q", "{case}", "-o", "{out}" + "x" * 300], 2, r"(File name too long|cannot create)")
add("output", "sample-onto-scene.json", GOOD, ["sample", "{case}", "-o", "{case}"], 2, r"{case}: (is an input|exists and was not written by ddem)")
add("output", "elastic-onto-scene.json", GOOD, ["elastic", "{case}", "-o", "{case}"], 2, r"{case}: (is an input|exists and was not written by ddem)")
add("output", "elastic-onto-foreign.json", GOOD, ["elastic", "{case}", "-o", "{out}"], 2, r"{out}: exists and was not written by ddem", setup="out-is-file")
# A single output file whose name cannot be created: refused before computing (bench ran its
# minutes first, then failed to write).
add("output", "bench-name-too-long", None, ["bench", "--quick", "-o", "{out}" + "x" * 300 + ".json"], 2, r"File name too long")
add("output", "elastic-name-too-long.json", GOOD, ["elastic", "{case}", "-o", "{out}" + "x" * 300 + ".json"], 2, r"cannot write: File name too long")
add("output", "bench-onto-foreign.json", None, ["bench", "--quick", "-o", "{out}"], 2, r"{out}: exists and was not written by ddem", setup="out-is-file")
(HERE / "output" / "output").mkdir(parents=True, exist_ok=True)
(HERE / "output" / "output" / "README").write_text("A folder ddem did not write: a run must refuse to replace it.\n")

# --- command lines -----------------------------------------------------------------------------
add("cli", "no-subcommand", None, [], 2, r"(subcommand|required)")
add("cli", "unknown-subcommand", None, ["frobnicate"], 2, r"(frobnicate|subcommand is required)")
add("cli", "run-missing-scene", None, ["run"], 2, r"(SCENE|required)")
add("cli", "run-missing-file", None, ["run", "{dir}/no-such.json", "-o", "{out}"], 2, r"(no-such.json|not exist|cannot open)")
add("cli", "bench-seconds-zero", None, ["bench", "--seconds", "0"], 2, r"--seconds = 0: must be in")
add("cli", "bench-seconds-nan", None, ["bench", "--seconds", "nan"], 2, r"--seconds")
add("cli", "study-jobs-text", None, ["study", "{dir}/../study/ok.json", "-o", "{out}", "--jobs", "many"], 2, r"--jobs")
add("cli", "study-shard-3-of-2", None, ["study", "{dir}/../study/ok.json", "-o", "{out}", "--shard", "3/2"], 2, r"shard")
add("cli", "study-shard-0-of-0", None, ["study", "{dir}/../study/ok.json", "-o", "{out}", "--shard", "0/0"], 2, r"shard")
add("cli", "study-no-out", None, ["study", "{dir}/../study/ok.json"], 2, r"-o")
add("cli", "table-missing", None, ["table", "query", "{dir}/no-table.json", "--kt-over-kn", "0.3"], 2, r"no-table.json")
add("cli", "table-loo-missing", None, ["table", "loo", "{dir}/no-table.json"], 2, r"no-table.json")
add("cli", "table-loo-not-a-table", None, ["table", "loo", "{dir}/study/ok.json"], 2, r"ok.json")
# Batch queries (ddem table query --points) on the shipped DEM table: one line per bad point.
DEM_TABLE = "{dir}/../../../../results/tables/phi-dem.json"
QUERY_POINTS = ["table", "query", DEM_TABLE, "--points", "{case}"]
DAMAGED_TABLE = {"table": "ddem study table", "experiment": "elastic", "family": {}, "realisations": 1,
                 "axes": [{"name": "kt_over_kn"}], "columns": [{"name": "phi_e", "description": "E / kn"}],
                 "rows": [{"coords": {"kt_over_kn": 0.5}, "n": "two", "failed": 0, "failures": [],
                           "mean": [0.5], "sd": [0], "se": [0]}],
                 "points": [], "timing": {"points_seconds": []}}
add("table", "damaged-row.json", DAMAGED_TABLE, ["table", "loo", "{case}"], 2, r'{case}: /rows/0/n = "two": must be an integer')
add("table", "loo-worst-zero", None, ["table", "loo", DEM_TABLE, "--worst", "0"], 2, r"--worst")
add("table", "loo-worst-text", None, ["table", "loo", DEM_TABLE, "--worst", "many"], 2, r"--worst")
add("table", "points-missing.csv", None, ["table", "query", DEM_TABLE, "--points", "{dir}/no-points.csv"], 2, r"no-points.csv: cannot open")
add("table", "points-text.csv", "porosity,kt_over_kn\n0.1,much\n", QUERY_POINTS, 2, r"{case}:2: kt_over_kn = 'much' is not a finite number", raw=True)
add("table", "points-short-line.csv", "porosity,kt_over_kn\n0.1\n", QUERY_POINTS, 2, r"{case}:2: 1 values for the header's 2 axes", raw=True)
add("table", "points-outside.csv", "porosity,kt_over_kn\n0.1,0.3\n0.1,7\n", QUERY_POINTS, 2, r"{case}:3: kt_over_kn = 7: outside the table", raw=True)
add("table", "points-unknown-axis.csv", "porosity,kt_over_kn,temperature\n0.1,0.3,300\n", QUERY_POINTS, 2, r"{case}:2: temperature is not an axis", raw=True)
add("table", "points-missing-axis.csv", "porosity\n0.1\n", QUERY_POINTS, 2, r"{case}:2: give kt_over_kn", raw=True)
add("table", "points-header-only.csv", "porosity,kt_over_kn\n", QUERY_POINTS, 2, r"{case}: has no point below its header", raw=True)
add("table", "points-empty.csv", "", QUERY_POINTS, 2, r"{case}: is empty", raw=True)
add("table", "points-nan.csv", "porosity,kt_over_kn\n0.1,nan\n", QUERY_POINTS, 2, r"{case}:2: kt_over_kn = 'nan' is not a finite number", raw=True)
add("table", "points-and-options.csv", "porosity,kt_over_kn\n0.1,0.3\n", QUERY_POINTS + ["--porosity", "0.1"], 2, r"{case}: give the points either in this file or as axis options", raw=True)

# --- study files ----------------------------------------------------------------------------
STUDY_RUN = ["study", "-q", "{case}", "-o", "{out}"]
add("study", "ok.json", STUDY, ["study", "-q", "{case}", "-o", "{out}", "--shard", "1/1000"], 0, r"")
add("study", "unknown-experiment.json", patch(STUDY, "experiment", "bend"), STUDY_RUN, 2, r"{case}: /experiment")
add("study", "unknown-axis.json", patch(STUDY, "axes/temperature", [1]), STUDY_RUN, 2, r"{case}: /axes/temperature")
add("study", "empty-axis.json", patch(STUDY, "axes/kt_over_kn", []), STUDY_RUN, 2, r"{case}: /axes/kt_over_kn")
add("study", "negative-kt.json", patch(STUDY, "axes/kt_over_kn", [-1]), STUDY_RUN, 2, r"{case}: /axes/kt_over_kn")
# The axes of material parameters have the scene material's limits (physics/material.hpp).
add("study", "kt-above-scene-limit.json", patch(STUDY, "axes/kt_over_kn", [0.5, 2e6]), STUDY_RUN, 2,
    r"{case}: /axes/kt_over_kn/1 = 2e\+06: must be in \[0, 1e\+06\]")
add("study", "kn-over-ep-above-scene-limit.json", patch(STUDY, "axes/kn_over_ep", [1e10]), STUDY_RUN, 2,
    r"{case}: /axes/kn_over_ep/0 = 1e\+10: must be in \[0, 1e\+09\]")
add("study", "duplicate-values.json", patch(STUDY, "axes/kt_over_kn", [0.5, 0.5]), STUDY_RUN, 2, r"{case}: /axes: points 0 and 1 are the same point")
add("study", "realisations-zero.json", patch(STUDY, "realisations", 0), STUDY_RUN, 2, r"{case}: /realisations = 0")
add("study", "realisations-huge.json", patch(STUDY, "realisations", 10**9), STUDY_RUN, 2, r"{case}: /realisations")
# 1000 x 1000 x 1000 grid values x 1000 realisations: 1e12 points, counted before they are built
# (took 16 GB in a minute, still expanding, before the limit).
add("study", "points-huge.json", patch(patch(patch(patch(STUDY, "axes/kt_over_kn", [k / 1000 for k in range(1000)]),
                                                   "axes/kn_over_ep", [1 + k for k in range(1000)]),
                                             "axes/nu_p", [k / 2000 for k in range(1000)]), "realisations", 1000),
    STUDY_RUN, 2, r"{case}: 1000 kt_over_kn x 1000 kn_over_ep x 1000 nu_p x 1000 realisations = 1e\+12 points: at most 1e\+06")
add("study", "n-particles-huge.json", patch(STUDY, "sample/random_cell/n_particles", 10**12), STUDY_RUN, 2, r"{case}: /sample/random_cell/n_particles")
add("study", "porosity-one.json", patch(STUDY, "axes/porosity", [1.0]), STUDY_RUN, 2, r"{case}: /axes/porosity")
add("study", "nu-above-half.json", patch(patch(STUDY, "axes/kn_over_ep", [1]), "axes/nu_p", [0.7]), STUDY_RUN, 2, r"{case}: /axes/nu_p")
add("study", "syntax.json", '{"experiment": ', STUDY_RUN, 2, r"{case}:\d+:\d+: syntax error", raw=True)
add("study", "top-array.json", [STUDY], STUDY_RUN, 2, r"{case}: .*object")
# Stiffness over mass beyond double precision (dt_cr = 0): each point is rejected (exit 5, the
# reason in the journal), as a scene is refused, never stepped at dt = 0.
for experiment in ("step_limit", "quasi_static"):
    add("study", f"{experiment}-stiffness-over-mass-overflow.json",
        patch(patch(STUDY, "experiment", experiment), "material/rho_p", 1e-300), STUDY_RUN, 5, r"1 point failed")
add("study", "sample-file-missing.json", patch(STUDY, "sample", {"file": "no-such-sample.json"}), STUDY_RUN, 2,
    r'{case}: /sample/file = "no-such-sample.json": {dir}/no-such-sample.json: cannot open: No such file')
add("study", "onto-foreign-folder.json", STUDY, STUDY_RUN, 2, r"{out}: exists and was not written by ddem", setup="out-is-foreign-folder")

# --- LAMMPS export (ddem export lammps, ddem wave-compare) ---------------------------------------
EXPORT_RUN = ["export", "lammps", "{case}", "-o", "{out}"]
add("export", "ok.json", patch(WAVE, "material/kt_over_kn", 0.0), EXPORT_RUN, 0, r"")
add("export", "tangential-refused.json", WAVE, EXPORT_RUN, 2, r"{case}: /material/kt_over_kn = 0\.5: ")
add("export", "ddem-refused.json", patch(WAVE, "material", DDEM), EXPORT_RUN, 2, r"{case}: /material")
add("export", "bad-scene.json", patch(WAVE, "material/kn", -1), EXPORT_RUN, 2, r"{case}: /material/kn = -1")
add("export", "onto-itself.json", patch(WAVE, "material/kt_over_kn", 0.0), ["export", "lammps", "{case}", "-o", "{case}"], 2, r"{case}")
add("export", "unknown-tangential.json", patch(WAVE, "material/kt_over_kn", 0.0),
    ["export", "lammps", "{case}", "-o", "{out}", "--tangential", "bonds"], 2, r"(tangential|bonds)")
add("export", "compare-not-an-export", None, ["wave-compare", "{dir}"], 2, r"")
add("export", "compare-missing-folder", None, ["wave-compare", "no-such-folder"], 2, r"no-such-folder")

# --- calibration targets (ddem calibrate = ddem-calibrate) --------------------------------------
TARGET = {"model": "auto", "plane": "plane_strain", "E": 20e9, "nu": 0.2, "density": {"bulk": 2300},
          "porosity": 0.1013}
TARGET_RUN = ["calibrate", "-q", "{case}", "-o", "{out}", "--no-verify"]
add("target", "ok.json", TARGET, TARGET_RUN, 0, r"")
add("target", "empty-object.json", {}, TARGET_RUN, 2, r"{case}: /(density|porosity): missing required key")
add("target", "syntax.json", '{"E": 2e10,', TARGET_RUN, 2, r"{case}:\d+:\d+: syntax error", raw=True)
add("target", "unknown-key.json", patch(TARGET, "Young", 2e10), TARGET_RUN, 2, r"{case}: /Young = 2e10: unknown key")
add("target", "negative-E.json", patch(TARGET, "E", -2e10), TARGET_RUN, 2, r"{case}: /E = -2e10: must be >= 1e-30")
add("target", "string-E.json", patch(TARGET, "E", "20 GPa"), TARGET_RUN, 2, r"{case}: /E = \"20 GPa\": must be a number")
add("target", "nu-one.json", patch(TARGET, "nu", 1), TARGET_RUN, 2, r"{case}: /nu = 1: must be < 1")
add("target", "zero-tolerance.json", patch(TARGET, "nu_tolerance", 0), TARGET_RUN, 2, r"{case}: /nu_tolerance = 0")
add("target", "two-densities.json", patch(TARGET, "density/particle", 2500), TARGET_RUN, 2, r"{case}: /density")
add("target", "porosity-one.json", patch(TARGET, "porosity", 1), TARGET_RUN, 2, r"{case}: /porosity = 1")
add("target", "model-misspelt.json", patch(TARGET, "model", "dme"), TARGET_RUN, 2, r"{case}: /model")
add("target", "nothing-sets-kn.json", patch(TARGET, "E", DELETE), TARGET_RUN, 2, r"{case}: .*(E|c_l|c_s)")
add("target", "sample-file-missing.json", patch(TARGET, "sample", {"file": "no-such-sample.json"}), TARGET_RUN, 2,
    r'{case}: /sample/file = "no-such-sample.json": {dir}/no-such-sample.json: cannot open: No such file')
add("target", "infeasible.json", patch(patch(TARGET, "model", "dem"), "nu", 0.45), TARGET_RUN, 4, r"")
add("target", "onto-itself.json", TARGET, ["calibrate", "-q", "{case}", "-o", "{case}", "--no-verify"], 2, r"{case}")

(HERE / "cases.json").write_text(json.dumps({"cases": cases}, indent=1) + "\n")
print(f"{len(cases)} cases written to {HERE / 'cases.json'}")
