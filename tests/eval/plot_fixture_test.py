#!/usr/bin/python3
"""Runs scripts/eval/plot_results.py on the tiny CSV fixture and checks what it wrote: every chart
exists, is a PNG of the expected size, the summary counts match the fixture (8 speed-accuracy
rows of which 7 are plottable and 3 on the front), and a malformed CSV fails naming its line."""
import os
import shutil
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SCRIPT = os.path.join(ROOT, "scripts", "eval", "plot_results.py")
FIXTURE = os.path.join(ROOT, "tests", "eval", "data", "plot_fixture")


def png_size(path):
    with open(path, "rb") as f:
        head = f.read(24)
    assert head[:8] == b"\x89PNG\r\n\x1a\n", f"{path} is not a PNG"
    return int.from_bytes(head[16:20], "big"), int.from_bytes(head[20:24], "big")


def main():
    out = tempfile.mkdtemp(prefix="holo_plot_")
    try:
        r = subprocess.run([sys.executable, SCRIPT, "--in", FIXTURE, "--out", out],
                           capture_output=True, text=True)
        assert r.returncode == 0, r.stderr
        lines = r.stdout.splitlines()
        assert "wrote speed_accuracy_toy.png: 7 points, 3 on the Pareto front" in lines, lines
        assert "wrote step_time_vs_points.png: 5 points" in lines, lines
        assert "wrote stability_camera_stop.png: 8 points, 1 event(s)" in lines, lines
        assert "wrote budget.png: 2 cases, 6 stages" in lines, lines
        assert os.path.getsize(os.path.join(out, "budget.png")) > 10000, "budget.png looks empty"
        for name, size in (("speed_accuracy_toy.png", (770, 550)),
                           ("step_time_vs_points.png", (770, 550)),
                           ("step_time_vs_pixels.png", (770, 550)),
                           ("stability_camera_stop.png", (770, 440))):
            got = png_size(os.path.join(out, name))
            assert got == size, f"{name}: {got} != {size}"
            assert os.path.getsize(os.path.join(out, name)) > 10000, f"{name} looks empty"
        bad = os.path.join(out, "bad")
        os.makedirs(bad)
        with open(os.path.join(bad, "speed_accuracy.csv"), "w") as f:
            f.write("exhibit,object,method,knob,value,frame_ms,mse,on_front\n")
            f.write("toy,vase,ours,view_px,128,fast,0.02,1\n")
        r = subprocess.run([sys.executable, SCRIPT, "--in", bad, "--out", bad],
                           capture_output=True, text=True)
        assert r.returncode == 1, r
        assert "speed_accuracy.csv:2: column frame_ms: not a number: 'fast'" in r.stderr, r.stderr
        print("plot fixture: ok")
    finally:
        shutil.rmtree(out)


if __name__ == "__main__":
    main()
