"""``uavrelay train``: TD3, TD3-PCA or E-TD3 into a run folder (Ctrl-C: exit 130)."""
from __future__ import annotations

import sys
from pathlib import Path

from .common import (
    INT,
    PROGRESS_CHOICES,
    SEED,
    UsageError,
    add_config_args,
    command_line,
    config_from_args,
)


def add_parser(sub):
    import uavrelay

    tr = sub.add_parser("train", help="train TD3, TD3-PCA or E-TD3 into a run folder",
                        description="Train an agent (the C++ loop) and write the run folder: "
                                    "episodes.csv, run.json, checkpoint.bin. Ctrl-C stops at a "
                                    "step boundary with the last checkpoint intact (exit 130); "
                                    "--resume continues.")
    add_config_args(tr)
    tr.add_argument("--algo", default="etd3", choices=uavrelay.ALGORITHMS,
                    help="td3 (raw map), td3_pca (PCA map) or etd3 (default)")
    tr.add_argument("--seed", type=SEED, default=0, help="run seed (default 0)")
    tr.add_argument("--episodes", type=INT, default=None,
                    help="episodes in all, counting those before a resume "
                         "(default: train.episodes)")
    tr.add_argument("--out", required=True, metavar="DIR", help="the run folder")
    tr.add_argument("--resume", action="store_true",
                    help="continue the run in --out from its checkpoint")
    tr.add_argument("--init", default=None, metavar="RUN",
                    help="fine-tune: start from the actor, critics and targets of RUN (a run "
                         "folder or its checkpoint.bin); not its replay, optimiser state or "
                         "episode count")
    tr.add_argument("--progress", default="auto", choices=PROGRESS_CHOICES,
                    help="auto: a bar on a terminal, else plain lines (default)")
    tr.set_defaults(func=run)


def resume_command(argv):
    """The command line that continues an interrupted `uavrelay train`."""
    argv = list(argv)
    if "--resume" not in argv:
        argv.append("--resume")
    return command_line(argv)


def _check_folder(out, resume):
    """training.check_run_folder, its refusals worded for the command line."""
    from .. import training

    out = Path(out)
    try:
        return training.check_run_folder(out, resume=resume,
                                         command="uavrelay train (checking the folder)")
    except training.RunFolderError as e:
        checkpoint = training.CHECKPOINT_FILE
        message = {
            "no_checkpoint": f"--resume: '{out}' holds no {checkpoint} to continue; "
                             f"run without --resume to start a new run",
            "holds_run": f"--out: '{out}' already holds a run ({checkpoint}); "
                         f"add --resume to continue it, or choose another --out",
            "not_a_directory": f"--out: '{out}' exists and is not a directory",
        }[e.kind]
        raise UsageError(message) from None


def _print_result(args, trainer, out):
    from .. import training

    history = training.history_frame(trainer.history)
    done = int(trainer.episodes_done)
    print(f"trained {args.algo} (seed {trainer.seed}) for {done} episodes in all, "
          f"{int(trainer.total_steps)} steps")
    if len(history):
        last = history.iloc[-1]
        print(f"last episode {int(last['episode'])}: return {last['return']:.3f}, "
              f"min user power {last['min_user_power_dbm']:.1f} dBm, "
              f"critic loss {last['critic_loss']:.4g}, sigma {last['sigma']:.3g}")
        evals = history.dropna(subset=["eval_return"])
        if len(evals):
            best = evals.loc[evals["eval_return"].idxmax()]
            print(f"evaluation: last {evals['eval_return'].iloc[-1]:.3f} (episode "
                  f"{int(evals['episode'].iloc[-1])}), best {best['eval_return']:.3f} "
                  f"(episode {int(best['episode'])})")
    print(f"wrote {out.resolve()} ({training.EPISODES_FILE}, {training.RUN_FILE}, "
          f"{training.CHECKPOINT_FILE}); evaluate with: uavrelay evaluate --run {out}")


def run(args) -> int:
    from .. import training

    # Another writer first (FolderBusyError naming it), before the folder's content is
    # judged; the trainer takes the lock again for the run.
    out = _check_folder(args.out, args.resume)
    config = config_from_args(args)
    trainer = training.make_trainer(config, algo=args.algo, seed=args.seed,
                                    episodes=args.episodes, out=out, progress=args.progress,
                                    resume=args.resume, init=args.init)
    try:
        trainer.run()
    except KeyboardInterrupt:  # the trainer ended a progress bar's line
        info = training.interruption(trainer)
        message = training.interruption_message(info, resume_command(args.argv))
        print(f"uavrelay train: {message}", file=sys.stderr)
        return 130
    _print_result(args, trainer, out)
    return 0
