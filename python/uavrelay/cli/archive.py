"""``uavrelay archive``: an experiment folder as one archive (NAME.csv.gz +
NAME.json.gz, without checkpoints), or an archive back into folders
(docs/reproduction.md, "Archive format")."""
from __future__ import annotations

from .common import UsageError


def add_parser(sub):
    ar = sub.add_parser("archive", help="pack an experiment folder into one archive, or unpack",
                        description="Pack an experiment folder (or a folder of them) into "
                                    "NAME.csv.gz, every run's episodes, and NAME.json.gz, the "
                                    "other files, without checkpoints; `uavrelay report` and "
                                    "uavrelay.analysis read it as they read the folder "
                                    "(docs/reproduction.md, \"Archive format\").")
    ar.add_argument("source", metavar="SRC",
                    help="the experiment folder, or with --unpack the archive (NAME.csv.gz)")
    ar.add_argument("--out", required=True, metavar="DEST",
                    help="the archive to write (NAME.csv.gz), or with --unpack the folder")
    ar.add_argument("--unpack", action="store_true",
                    help="re-create the folders of archive SRC under DEST, byte for byte")
    ar.add_argument("--finished-only", action="store_true",
                    help="pack only the finished runs (default: every run folder)")
    ar.set_defaults(func=run)


def run(args) -> int:
    from ..experiments import archive

    if args.unpack:
        n = archive.unpack(args.source, args.out)
        print(f"unpacked {n} run folders of {args.source} into {args.out}")
        return 0
    if not args.out.endswith(archive.SUFFIX):
        raise UsageError(f"--out: the archive's name must end in {archive.SUFFIX}, "
                         f"got {args.out!r}")
    done = archive.pack(args.source, args.out, finished_only=args.finished_only)
    print(f"wrote {done['archive']} ({done['runs']} runs, {done['rows']} episode rows) and "
          f"{done['index']}")
    return 0
