"""Ontogeny: developmental hierarchies of NEAT control modules (Hagnaars 2014), emitted as C.

The package by concern, lowest layer first; each part imports only the parts below it, and no
module imports itself back through others (tests/test_layers.py reads every import, those inside
functions too):

    core         paths, checks, the input/output contract, the model, the network and its
                 runtime (runtime_c through ctypes), controller.json, and the definitions that
                 the generated C repeats: the reflex player, the stepper, the muscle and motor
                 layers
    train        specs, tasks, perturbations, NEAT and CMA-ES, start genomes, the stepper's
                 search, the trainer; controller_task reads back what a controller was trained on
    generator    controller.json -> allocation-free C through CasADi (the generator/ folder)
    harness      the C harness driver (build, run, render) and the benchmarks
    robustness   `ontogeny robustness`: pushes survived, through the harness
    recovery     push recovery: the step reflex's training (`reflex-train`), the stepper's
                 (`step-train`), and the stepping prototypes the reflex grew from
    muscles      the muscle models' writers and the motor layer's training
    experiments  the thesis experiment, Ray sweeps, the report, the demo
    cli          the `ontogeny` command, on top

robustness, recovery and muscles sit side by side and import none of each other.
"""

__version__ = "0.1.0"
