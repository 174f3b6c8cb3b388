#!/usr/bin/python3
"""Where a replay's CPU goes, by pipeline stage (a bench job, not CI): records
`probeless replay DIR --preset P --json` under `perf record` with DWARF call
graphs, then files every sample under the first stage whose function is on its
call stack (root first), and prints CPU ms per frame for each stage.

The stacks of OpenCV's worker threads start in TBB, not in a stage, so their
samples are filed by the parallel loop's body: SGBM's (calib3d) as disparity,
the normals' loops as normals (the frames' and the static scene's, which the
workers cannot tell apart), the V_sky field's marches as the static V_sky,
the per-sample gathers' marches (gather_hemisphere's loop) as samples.
Samples count CPU time of every thread, so the figures are CPU, not wall,
and hold under load (the sampling rate's statistics aside: ~1/sqrt(samples)).

  bench/perf_stages.py --probeless build/src/cli/probeless \\
      --recording ../shared/data/courtyard-demo --preset fast [--hz 499]
"""
import argparse, collections, json, os, re, subprocess, sys, tempfile

# (stage, pattern): the first stage, root first along the stack, wins.
STAGES = [
    ("decoding the recording (replay only)", r"RecordingReader::load|decode_colour_image|decode_png"),
    ("process start and exit", r"^_dl_start$|^dl_main$|^_dl_init$|^exit$|_dl_fini|__run_exit_handlers|"
     r"RecordingReader::RecordingReader|^_dl_relocate_object$|^_dl_catch_exception$"),
    ("static depth model", r"StaticDepthModel::update"),
    ("search range", r"SearchRange::update|follow_search_range|disparity_from_depth"),
    ("shadow", r"ShadowDetector::process|detect_shadows|probeless::shadow::"),
    ("samples", r"build_samples|Pipeline::Impl::sample\b|GatherHistory|gather_hemisphere"),
    ("estimate", r"IlluminationEstimator|estimate_detail|probeless::estimate::"),
    ("linearise", r"probeless::linearise"),
    ("disparity", r"compute_disparity|StereoSGBM|SGBM|cv::.*Stereo"),
    ("depth", r"depth_from_disparity"),
    ("normals", r"estimate_normals|cell_integral|choose_cell_planes|fit_candidates|noise_level|changed_cells|"
                r"mark_uniform_cells|row_normals|fitted_normals"),
    ("exposure", r"exposure_of|ground_mean_of"),
    ("gather maps", r"make_gather_maps"),
    ("sun", r"solar_position"),
    ("static V_sky", r"SkyViewField"),
]
FALLBACK = [
    ("prepare, other", r"Pipeline::Impl::prepare"),
    ("finish, other", r"Pipeline::Impl::finish"),
    ("runner and report output", r"JobRun|run_frames|probeless::cli"),
    ("OpenCV's pool waiting", r"tbb"),
]
STATIC_THREAD = re.compile(r"StaticSceneUpdates::run_update|StaticSceneUpdates::worker")


def stage_of(stack):
    """stack: (symbol, dso) pairs, leaf first."""
    syms = [s for s, _ in stack]
    static = any(STATIC_THREAD.search(s) for s in syms)
    for s in reversed(syms):
        for name, pattern in STAGES:
            if re.search(pattern, s):
                if static and name == "normals":
                    return "static scene's normals (its own thread)"
                return name
    if static:
        return "static V_sky"
    for name, pattern in FALLBACK:
        if any(re.search(pattern, s) for s in syms):
            return name
    if any("libopencv_calib3d" in d for _, d in stack):
        return "disparity"
    return "unattributed"


def samples_of(script_text):
    stack, counts = [], collections.Counter()
    for line in script_text.splitlines() + [""]:
        if not line.strip():
            if stack:
                counts[stage_of(stack)] += 1
            stack = []
            continue
        m = re.match(r"\s+[0-9a-f]+ (.*) \((.*)\)$", line)
        if m:
            stack.append((m.group(1), os.path.basename(m.group(2))))
    return counts


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--probeless", required=True)
    ap.add_argument("--recording", required=True)
    ap.add_argument("--preset", default="balanced")
    ap.add_argument("--hz", type=int, default=499)
    a = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        data, out = os.path.join(tmp, "perf.data"), os.path.join(tmp, "replay.jsonl")
        with open(out, "w") as f:
            subprocess.run(["perf", "record", "-q", "-F", str(a.hz), "--call-graph", "dwarf,16384", "-o", data,
                            "--", a.probeless, "replay", a.recording, "--preset", a.preset, "--json"],
                           stdout=f, check=True)
        frames = sum(1 for line in open(out) if line.strip().startswith("{"))
        text = subprocess.run(["perf", "script", "-i", data, "-F", "comm,tid,period,ip,sym,dso"],
                              capture_output=True, text=True, check=True).stdout
    counts = samples_of(text)
    total = sum(counts.values())
    per_frame = lambda n: n / a.hz * 1000 / max(1, frames)
    print(f"{a.preset} on {a.recording}: {frames} frames, {total} samples, "
          f"{per_frame(total):.1f} ms CPU per frame")
    for name, n in counts.most_common():
        print(f"  {name:44s} {per_frame(n):7.1f} ms/frame")


if __name__ == "__main__":
    sys.exit(main())
