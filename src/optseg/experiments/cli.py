"""Commands for data and experiments: ``simulate`` and ``reproduce``."""
from __future__ import annotations

import json


def register(commands) -> None:
    p = commands.add_parser("simulate", help="simulate the paper's training participants and test subjects")
    p.add_argument("--participants", type=int, default=18, help="training participants (default 18)")
    p.add_argument("--seed", type=int, default=0, help="random seed (same seed, same bytes)")
    p.add_argument("--out", required=True, help="training log (.csv, .jsonl or .parquet)")
    p.add_argument("--test-out", help="test-session log of the two scripted subjects")
    p.set_defaults(run=_simulate)

    p = commands.add_parser("reproduce", help="run the whole paper: segmentation, options, learning, report")
    p.add_argument("--out", required=True, help="output folder (results.json, figures, report.html)")
    p.add_argument("--seeds", type=int, default=30, help="learning seeds per configuration (default 30)")
    p.add_argument("--quick", action="store_true", help="a run of seconds with fewer seeds and draws")
    p.add_argument("--demos", help="training demonstrations to use instead of simulated ones")
    p.add_argument("--test", help="test-session log with gold 'segment' labels")
    p.add_argument("--data-seed", type=int, default=0, help="seed of the simulated data (default 0)")
    p.set_defaults(run=_reproduce)


def _simulate(args) -> int:
    from ..logs import write_log
    from ..simulate import simulate_test, simulate_training

    if args.participants < 1:
        raise SystemExit("optseg simulate: --participants must be at least 1")
    write_log(simulate_training(args.participants, args.seed), args.out)
    if args.test_out:
        write_log(simulate_test(seed=args.seed), args.test_out)
    return 0


def _reproduce(args) -> int:
    from .paper import ReproduceConfig, reproduce

    config = ReproduceConfig(seeds=args.seeds, quick=args.quick, demos=args.demos, test=args.test,
                             data_seed=args.data_seed)
    results = reproduce(args.out, config)
    seg = results["segmentation"]["aggregate"]["boundary_f1"]
    print(json.dumps({"out": args.out, "aggregate_boundary_f1": seg, "runtime_s": results["runtime_s"]}))
    return 0
