"""Walking with the heading held (`--hold-heading`: the generated <prefix>_heading_command closes
the loop the stepper's turning leaves open), in the harness (the generated C), MuJoCo and Bullet,
beside the same commands open loop. Each row: from rest, the command from 0.5 s, measured from
2.5 s to the end (the harness's measure: the COM's mean world velocity and the heading's mean
turn rate, unwrapped). The heading starts along world +x, so held, world x is forward.
--without LIST masks modules off in every run (the harness's; e.g. the character's reaching,
which was not trained to walk).
Usage: python docs/walking-report/held_heading.py RUN [SECONDS] [--without LIST]"""
import sys

from harness_args import engines, take

from ontogeny.harness import driver as harness

ROWS = [(0.3, 0.0), (0.6, 0.0), (0.9, 0.0), (1.0, 0.0), (1.2, 0.0), (-0.5, 0.0), (0.0, 0.5), (0.6, 0.5), (0.6, -0.5), (0.0, 1.0),
        (0.6, 1.0)]
without, argv = take(sys.argv[1:], "--without")
run = argv[0]
seconds = float(argv[1]) if len(argv) > 1 else 12.0
print(f"{run}: {seconds:g} s per row, the harness (generated C)" + (f", {without[1]} masked off" if without else ""))
print("| engine | forward, turn commanded | open loop: x (m/s), turn (rad/s) | held: x (m/s), turn (rad/s) |")
print("| --- | --- | --- | --- |")
for engine, b, on in engines(run, 1):
    for fwd, turn in ROWS:
        cells = []
        for held in (False, True):
            args = ["--command", f"0.5:{fwd}:0:{turn}", "--duration", repr(seconds)] + (["--hold-heading"] if held else [])
            args += on + without
            beh = harness.run_json(b, args, timeout=3600)["behaviour"]
            seg = beh["commands"][0]
            cells.append(f"falls at {beh['fall_time_s']:.1f} s" if beh["fell"] else
                         f"{seg['measured_x_mps']:+.2f}, {seg['measured_turn_radps']:+.2f}")
        print(f"| {engine} | {fwd:+.1f}, {turn:+.1f} | {cells[0]} | {cells[1]} |", flush=True)
