"""Measure the perception pipeline and write docs/perception-accuracy.md.

    .venv/bin/python docs/make_perception_accuracy.py [--sessions 18] [--detail-sessions 2]

Three measurements, all on noise-free simulated training sessions (so every error is perception's):
1. speed of tracking + event detection alone, on pre-rendered 640×480 webcam frames, OpenCV on one thread;
2. accuracy with the renderer's default timing (25 frames per primitive at 15 fps, as ``optseg render``
   draws), on the first ``--detail-sessions`` sessions, for the ``clean`` and ``webcam`` presets, and for
   webcam video perceived with the calibration of a clean picture (what ``perceive`` does without one);
3. ``through_vision`` (6 frames per primitive) on ``--sessions`` sessions, for both presets;
4. a stress sweep: the webcam preset with one effect made much worse at a time, ``through_vision`` on the
   first ``--detail-sessions`` sessions — where the tracker stops coping;
5. smaller frames (480×360, 320×240) with ``through_vision``'s timing on the first session — why it uses
   640×480.
"""
from __future__ import annotations

import argparse
import dataclasses
import platform
import sys
import time
from pathlib import Path

import cv2
import numpy as np

from optseg.fileio import write_text
from optseg.logs import build_log
from optseg.perception.accuracy import score
from optseg.perception.camera import PRESETS
from optseg.perception.events import EventDetector
from optseg.perception.pipeline import (
    VISION_FRAME,
    VISION_TIMING,
    event_rows,
    factory_calibration,
    perceive,
    script_from_log,
    through_vision,
    truth_rows,
)
from optseg.perception.render import SessionRenderer, Timing
from optseg.perception.scene import Frame
from optseg.perception.track import Tracker
from optseg.simulate import NO_NOISE, ParticipantModel, simulate_training

OUT = Path(__file__).with_name("perception-accuracy.md")


def speed(log, frames_wanted: int = 3000) -> dict:
    camera = PRESETS["webcam"]
    calibration = factory_calibration(VISION_FRAME, camera)
    start, steps = script_from_log(log, log.session_ids[0])
    renderer = SessionRenderer(start, steps, VISION_FRAME, Timing(), camera, seed=0)
    began = time.perf_counter()
    frames = [f for f, _ in zip(renderer.frames(), range(frames_wanted))]
    render_s = time.perf_counter() - began
    tracker, detector = Tracker(calibration), EventDetector(calibration)
    began = time.process_time()
    quiet = []
    for index, image in enumerate(frames):
        obs = tracker.observe(image)
        detector.feed(index, obs)
        if not obs.hand:
            quiet.append(image)
    track_s = time.process_time() - began
    began = time.process_time()
    for image in quiet:
        tracker.observe(image)
    quiet_s = time.process_time() - began
    return {"frames": len(frames), "track_fps": len(frames) / track_s, "render_fps": len(frames) / render_s,
            "quiet": len(quiet), "quiet_fps": len(quiet) / quiet_s}


def detail(log, preset: str, sessions: int, calibrated_with: str | None = None) -> dict:
    """``calibrated_with``: the preset of the reference picture, when it is not the video's own."""
    camera, truth, seen, frames = PRESETS[preset], [], [], 0
    calibration = factory_calibration(VISION_FRAME, PRESETS[calibrated_with or preset])
    for k, session in enumerate(log.session_ids[:sessions]):
        start, steps = script_from_log(log, session)
        renderer = SessionRenderer(start, steps, VISION_FRAME, Timing(), camera, seed=k)
        events, count = perceive(renderer.frames(), calibration, progress=True, total=renderer.n_frames, desc=session)
        frames += count
        seen += event_rows(events, session, renderer.timing.fps)
        truth += truth_rows(renderer, session)
    result = score(build_log(truth), build_log(seen))
    result["frames"] = frames
    return result


STRESS = {"noise σ 12": {"noise": 12.0}, "noise σ 20": {"noise": 20.0}, "blur σ 2": {"blur": 2.0},
          "blur σ 3": {"blur": 3.0}, "shake 5 px": {"shake": 5.0}, "JPEG q 20": {"jpeg": 20},
          "drift ±35 %": {"drift": 0.35}}


def stress(log) -> dict:
    base = PRESETS["webcam"]
    return {name: through_vision(log, dataclasses.replace(base, **change), seed=0, progress=False)[1]
            for name, change in STRESS.items()}


def smaller_frames(log) -> dict:
    """F1 and state accuracy of the first session at smaller sizes, ``through_vision`` timing."""
    session, results = log.session_ids[0], {}
    start, steps = script_from_log(log, session)
    for size in ((480, 360), (320, 240)):
        for name in ("clean", "webcam"):
            camera, frame = PRESETS[name], Frame(*size)
            renderer = SessionRenderer(start, steps, frame, VISION_TIMING, camera, seed=0)
            events, _ = perceive(renderer.frames(), factory_calibration(frame, camera))
            r = score(build_log(truth_rows(renderer, session)), build_log(event_rows(events, session, 15.0)))
            results[(size, name)] = r
    return results


def confusions(result: dict, limit: int = 12) -> list[str]:
    labels, matrix = result["labels"], np.array(result["confusion"])
    pairs = [(matrix[i, j], labels[i], labels[j]) for i in range(len(labels)) for j in range(len(labels))
             if i != j and matrix[i, j]]
    pairs.sort(key=lambda p: -p[0])
    return [f"| {a} | {b} | {n} |" for n, a, b in pairs[:limit]] or ["| — | — | 0 |"]


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sessions", type=int, default=18)
    parser.add_argument("--detail-sessions", type=int, default=2)
    args = parser.parse_args(argv)
    cv2.setNumThreads(1)
    log = simulate_training(max(args.sessions, args.detail_sessions), seed=0, model=ParticipantModel(noise=NO_NOISE))
    fast = speed(log)
    details = {p: detail(log, p, args.detail_sessions) for p in PRESETS}
    details["webcam, calibrated on a clean picture"] = detail(log, "webcam", args.detail_sessions, "clean")
    sub = log.select(log.session_ids[:args.sessions])
    vision = {p: through_vision(sub, p, seed=0, progress=True)[1] for p in PRESETS}
    stressed = stress(log.select(log.session_ids[:args.detail_sessions]))
    small = smaller_frames(log)
    lines = [
        "# Perception accuracy and speed",
        "",
        f"Written by `docs/make_perception_accuracy.py` (Python {platform.python_version()}, OpenCV "
        f"{cv2.__version__}, {platform.machine()}); numbers as measured, one run, seed 0.  Ground truth: "
        "noise-free simulated training sessions (`simulate_training(..., model=ParticipantModel(noise=NO_NOISE))`), "
        "so every error below is the vision system's.  Alignment: edit distance between the true and the "
        "perceived action sequences (see `docs/perception.md`).",
        "",
        "Camera presets:", "", *(f"- `{name}`: `{camera}`" for name, camera in PRESETS.items()), "",
        "## Speed (640×480, one core)",
        "",
        f"Tracking + event detection alone, on {fast['frames']} pre-rendered `webcam` frames, OpenCV limited "
        f"to one thread, CPU time: **{fast['track_fps']:.0f} frames/s**.  Rendering those frames "
        f"(wall clock, including the camera effects): {fast['render_fps']:.0f} frames/s.  A frame with a hand "
        f"in view is only checked for skin; the {fast['quiet']} quiet frames among them, each fully analysed "
        f"(colour masks, blobs, stacks, light), alone: **{fast['quiet_fps']:.0f} frames/s**.",
        "",
        f"## Default render timing ({Timing().per_step} frames per primitive, {args.detail_sessions} sessions)",
        "",
        "| preset | true events | perceived | action precision | recall | F1 | state accuracy | frames |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for p, r in details.items():
        lines.append(f"| {p} | {r['events_true']} | {r['events_perceived']} | {r['precision']:.4f} | "
                     f"{r['recall']:.4f} | {r['f1']:.4f} | {r['state_accuracy']:.4f} | {r['frames']} |")
    lines += ["", f"## `through_vision` ({sub.session_ids[0]}…{sub.session_ids[-1]}, {len(sub)} primitives)", "",
              "| preset | frames/primitive | action precision | recall | F1 | state accuracy | frames | seconds "
              "| frames/s |",
              "|---|---|---|---|---|---|---|---|---|"]
    for p, s in vision.items():
        lines.append(f"| {p} | {s['frames_per_step']} | {s['precision']:.4f} | {s['recall']:.4f} | {s['f1']:.4f} | "
                     f"{s['state_accuracy']:.4f} | {s['frames']} | {s['seconds']:.1f} | {s['frames_per_second']:.0f} |")
    lines += ["", "Seconds are wall clock for rendering and perceiving together, single process.", "",
              f"## Stress: the webcam preset with one effect made worse (`through_vision`, {args.detail_sessions} "
              "sessions)", "", "The change replaces one field of the webcam preset.", "",
              "| change | action precision | recall | F1 | state accuracy |", "|---|---|---|---|---|"]
    for name, s in stressed.items():
        lines.append(f"| {name} | {s['precision']:.4f} | {s['recall']:.4f} | {s['f1']:.4f} | "
                     f"{s['state_accuracy']:.4f} |")
    lines += ["", f"## Smaller frames ({log.session_ids[0]}, `through_vision` timing)", "",
              "| frame | preset | action F1 | state accuracy |", "|---|---|---|---|"]
    for (size, name), r in small.items():
        lines.append(f"| {size[0]}×{size[1]} | {name} | {r['f1']:.4f} | {r['state_accuracy']:.4f} |")
    lines.append("")
    tables = (("default timing", details), ("through_vision", {p: s["vs_rendered"] for p, s in vision.items()}))
    for title, results in tables:
        for p, r in results.items():
            lines += [f"### Confusions, {title}, {p} (true → perceived, ∅ = none; largest first)", "",
                      "| true | perceived | count |", "|---|---|---|", *confusions(r), ""]
    write_text(OUT, "\n".join(lines))
    print(f"wrote {OUT}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
