"""The ``ptr`` command.

    ptr                       the interactive interpreter (same as ``ptr repl``)
    ptr run FILE.ptr|-        run a session script against the Drake arm
    ptr check FILE…           parse, expand and check scripts (no Drake)
    ptr fmt FILE…             print scripts in canonical form (no Drake)
    ptr al MODEL              compile a saved model (.json) or AL file to AL (no Drake);
                              --procedure: the AL program of its steps
    ptr lsp                   the language server for editors, over stdio (no Drake)
    ptr doc LIB.ptr…          a Markdown reference of libraries' macros (no Drake)
    ptr export MODEL --to F   export a saved model or AL file as sdf, urdf, directives or tf (no Drake)
    ptr help [COMMAND]        the same as ptr --help (ptr COMMAND --help)
    ptr serve [FILE.ptr]      the session behind a web page (a teach pendant; needs aiohttp)

Drake is imported only by the commands that need the arm (run, repl).
"""
from __future__ import annotations

import os
import sys

VERSION = "0.1.0"

# numpy's OpenBLAS starts a worker thread for every other core when numpy is imported, and
# each spins, using a core, for a while before it sleeps (measured: a 1,000-statement
# ``ptr run`` took 0.046 s of CPU time in 0.031 s of wall time; 0.030 in 0.030 with one
# thread).  Our matrices are 3×3 and 4×4, which OpenBLAS works on one thread anyway: one
# thread, unless the person running ptr says otherwise.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")


def _interrupted_while_starting(signum, frame) -> None:
    """Ctrl-C before the command has started: exit 130 at once, without a traceback.

    Start-up is mostly imports (numpy, Drake, prompt_toolkit) and loading the arm.  Python's
    own KeyboardInterrupt raised there is turned by a C extension's initialisation into an
    ImportError (``PyCapsule_Import could not import module "datetime"``) that no ``except
    KeyboardInterrupt`` catches, and leaves half-made modules behind.  Nothing has been done
    that needs undoing yet, so the process ends here."""
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except Exception:   # a buffer in the middle of a write (reentrant): what it has is lost
            pass
    os.write(2, b"interrupted\n")
    os._exit(130)


_starting: list = []    # the SIGINT handler that start-up replaced, while it lasts


def starting() -> None:
    """Start-up begins: Ctrl-C prints "interrupted" and exits 130 however deep in an import it
    lands. ``main`` calls it first thing; ``started`` ends it. Only in the main thread."""
    import signal
    import threading
    if threading.current_thread() is threading.main_thread() and not _starting:
        _starting.append(signal.signal(signal.SIGINT, _interrupted_while_starting))


def started() -> None:
    """Start-up is over (the imports done, the arm loaded): Ctrl-C raises KeyboardInterrupt
    again, which stops a statement or a motion and which each command handles. Called by
    each command where its own work begins; a second call does nothing."""
    if _starting:
        import signal
        signal.signal(signal.SIGINT, _starting.pop())


COMMANDS = ("run", "check", "fmt", "al", "lsp", "doc", "export", "repl", "serve")


def _parser(only: str | None = None) -> argparse.ArgumentParser:
    """The command line's parser; with ``only`` (a command named first on the line), only
    that command's subparser is built (argparse's help texts cost milliseconds to set up)."""
    import argparse
    p = argparse.ArgumentParser(
        prog="ptr",
        description="The pointing system (Grossman & Taylor, Stanford AIM-274): build AL world "
                    "models by pointing at parts with a simulated Stanford arm.",
        epilog="Run 'ptr COMMAND --help' (or 'ptr help COMMAND') for a command's options. "
               "Docs: docs/ in the repository.")
    p.add_argument("--version", action="version", version=f"ptr {VERSION}")
    sub = p.add_subparsers(dest="command", metavar="COMMAND")

    def arm_opts(q):
        q.add_argument("--scene", metavar="FILE", help="load this scene instead of the default workstation")
        q.add_argument("--arm", metavar="FILE",
                       help="the arm in the simulated workcell: a URDF or SDFormat robot "
                            "description, or fr3 (the shipped Franka FR3) or stanford (the "
                            "default); see docs/scene.md")
        q.add_argument("--arm-flange", metavar="LINK",
                       help="the link or frame of --arm's robot that is ARM (default: the tip "
                            "link of its chain)")
        q.add_argument("--arm-base", metavar="'X Y Z [R P Y]'",
                       help="the arm's root link in the world, metres and degrees (default: the "
                            "scene's arm_mount frame)")
        q.add_argument("--arm-pointer", metavar="'X Y Z [R P Y]'",
                       help="the pointer's mount in ARM's frame, metres and degrees (default: "
                            "on ARM's origin along its +z)")
        q.add_argument("--no-arm", action="store_true",
                       help="run without the arm (no Drake): editor and arithmetic only")
        q.add_argument("-I", "--lib", action="append", default=[], metavar="DIR",
                       help="another folder to search for 'use' libraries")
        q.add_argument("--view", action="store_true",
                       help="show the workcell in 3-D (Drake's Meshcat, on localhost; prints the address)")
        q.add_argument("--camera", action="append", default=[], metavar="NAME=SOURCE",
                       help="a real camera for 'camera NAME': an OpenCV capture device "
                            "(/dev/video0, or its number) or a folder of images; may be repeated "
                            "(pip install 'pointing[vision]'); see docs/vision.md")
        q.add_argument("--robot", metavar="franka:ADDRESS",
                       help="drive a live Franka FR3 at ADDRESS through franky (pip install "
                            "'pointing[franka]'); our FR3 model stands in the scene; see docs/robots.md")

    def want(name: str) -> bool:
        return only is None or only == name

    if want("run"):
        _run_parser(sub, arm_opts)
    if want("check"):
        _check_parser(sub)
    if want("fmt"):
        _fmt_parser(sub)
    if want("al"):
        _al_parser(sub)
    if want("lsp"):
        _lsp_parser(sub)
    if want("doc"):
        _doc_parser(sub)
    if want("export"):
        _export_parser(sub)
    if want("repl"):
        _repl_parser(sub, arm_opts)
    if want("serve"):
        _serve_parser(sub, arm_opts)
    return p


def _run_parser(sub, arm_opts) -> None:
    r = sub.add_parser("run", help="run a session script",
                       description="Run a .ptr session script. Stops at the first error "
                                   "(exit status 1) unless --keep-going.")
    r.add_argument("file", help="the script, or - for standard input")
    r.add_argument("--keep-going", action="store_true", help="report an error and go on")
    r.add_argument("--allow-motion", action="store_true",
                   help="with --robot: let the script move the live robot under computer control "
                        "(amove, dmove); each motion is still announced, Ctrl-C stops it")
    r.add_argument("--al", metavar="OUT.al", help="write the final tree's AL declarations here")
    r.add_argument("--save", metavar="OUT.json", help="save the final tree (the whole model) here")
    r.add_argument("--export", action="append", default=[], metavar="FORMAT:FILE", type=_export_spec,
                   help="export the final tree (the whole model) as FORMAT (sdf, urdf, directives, "
                        "tf) to FILE; may be repeated")
    r.add_argument("--no-check", action="store_true",
                   help="do not check the script before running it (see ptr check)")
    arm_opts(r)


def _check_parser(sub) -> None:
    c = sub.add_parser("check", help="check scripts without running them",
                       description="Parse, expand macros and check scripts (stack types, "
                                   "arity, names of macros …) without Drake.")
    c.add_argument("files", nargs="+", metavar="FILE")


def _fmt_parser(sub) -> None:
    f = sub.add_parser("fmt", help="print scripts in canonical form")
    g = f.add_mutually_exclusive_group()
    g.add_argument("--ascii", action="store_true", help="ASCII spellings (<- ^ /\\ \\/)")
    g.add_argument("--unicode", action="store_true", help="Unicode spellings (← ↑ ∧ ∨), the default")
    f.add_argument("--check", action="store_true", help="print a unified diff of what would change (nothing if the file is canonical); exit 1 if any file would")
    f.add_argument("files", nargs="+", metavar="FILE")


def _al_parser(sub) -> None:
    a = sub.add_parser("al", help="compile a saved model or AL file to AL declarations")
    a.add_argument("model", help="MODEL.json (from save) or MODEL.al")
    a.add_argument("-o", "--output", metavar="OUT.al", help="write here instead of standard output")
    a.add_argument("--units", choices=["inches", "cm", "mm", "m"],
                   help="length unit of the output (default: the model's)")
    a.add_argument("--system", action="store_true",
                   help="include the system's own nodes (FIDUCIAL, ARM, POINTER) as a session "
                        "that loads MODEL has them (starts the simulated workcell)")
    a.add_argument("--procedure", action="store_true",
                   help="write the AL program that assembles the model's steps: the first "
                        "step's declarations, then the motions into each later step")


def _lsp_parser(sub) -> None:
    ls = sub.add_parser("lsp", help="the language server for editors (stdio)",
                        description="A Language Server Protocol server for .ptr files on "
                                    "standard input and output: diagnostics, completion, hover, "
                                    "definitions, references, symbols, formatting. Needs the "
                                    "extra pointing[lsp] (pygls). See docs/editors.md.")
    ls.add_argument("--stdio", action="store_true", help="talk over stdio (the default; "
                                                         "accepted because editors pass it)")


def _doc_parser(sub) -> None:
    d = sub.add_parser("doc", help="a Markdown reference of libraries' macros",
                       description="Write a Markdown reference of the macros of each library: "
                                   "signature, leading comment, where defined, what it calls.")
    d.add_argument("files", nargs="+", metavar="LIB.ptr")
    d.add_argument("-o", "--output", metavar="OUT.md", help="write here instead of standard output")


def _export_parser(sub) -> None:
    x = sub.add_parser("export", help="export a saved model or AL file (SDFormat, URDF, Drake "
                                      "model directives, a ROS 2 /tf_static bag)",
                       description="Export a saved model (.json) or AL file without Drake: "
                                   "sdf (SDFormat frames), urdf (links and fixed joints), "
                                   "directives (Drake model directives), tf (a ROS 2 bag of "
                                   "/tf_static, a folder: needs -o). Lengths in metres.")
    x.add_argument("model", help="MODEL.json (from save) or MODEL.al")
    x.add_argument("--to", required=True, metavar="FORMAT", type=_export_format,
                   help="sdf, urdf, directives or tf")
    x.add_argument("-o", "--output", metavar="FILE",
                   help="write here (for tf: the bag's folder) instead of standard output")


def _repl_parser(sub, arm_opts) -> None:
    i = sub.add_parser("repl", help="the interactive interpreter (the default)")
    i.add_argument("--resume", metavar="JOURNAL", help="replay a journal, then carry on")
    i.add_argument("--journal", metavar="FILE", help="where to write the journal")
    arm_opts(i)


def _serve_parser(sub, arm_opts) -> None:
    w = sub.add_parser("serve", help="the session behind a web page (a teach pendant)",
                       description="Run one session (the REPL's: journal, --resume) behind a web "
                                   "page on 127.0.0.1; prints its address with a fresh token. "
                                   "See docs/web.md.")
    w.add_argument("file", nargs="?", metavar="FILE.ptr", help="a script to run first, as if typed")
    w.add_argument("--port", type=int, metavar="N",
                   help="the port (default 8700 or the next free one; 0: any free port)")
    w.add_argument("--host", metavar="ADDRESS",
                   help="listen on this address instead of 127.0.0.1 (other computers can then "
                        "reach the page: it warns)")
    w.add_argument("--resume", metavar="JOURNAL", help="replay a journal, then carry on")
    w.add_argument("--journal", metavar="FILE", help="where to write the journal")
    arm_opts(w)


def _export_format(text: str) -> str:
    from pointing.lang.ast import EXPORT_FORMATS
    fmt = text.lower()
    if fmt not in EXPORT_FORMATS:
        import argparse
        raise argparse.ArgumentTypeError(f"there is no export format {text!r} "
                                         f"(formats are: {', '.join(EXPORT_FORMATS)})")
    return fmt


def _export_spec(text: str) -> tuple[str, str]:
    fmt, sep, path = text.partition(":")
    if not sep or not path:
        import argparse
        raise argparse.ArgumentTypeError(f"{text!r} is not FORMAT:FILE (as in sdf:cell.sdf)")
    return _export_format(fmt), path


def _plain_files(argv: list[str]):
    """``ptr check FILE…`` or ``ptr fmt FILE…`` with no option: the arguments the parser
    would give (without argparse, which takes milliseconds to import and set up); None for
    any other command line (an argument that begins with ``-``, other than ``-`` itself,
    goes to the parser)."""
    if argv[0] not in ("check", "fmt") or len(argv) < 2:
        return None
    for a in argv[1:]:
        if a.startswith("-") and a != "-":
            return None
    from types import SimpleNamespace
    if argv[0] == "check":
        return SimpleNamespace(command="check", files=argv[1:])
    return SimpleNamespace(command="fmt", files=argv[1:], ascii=False, unicode=False, check=False)


def main(argv: list[str] | None = None) -> int:
    starting()
    if argv is None:
        _as_program.append(True)
    try:
        status = _main(argv)
    finally:
        started()
    if argv is None and _model_read:
        _leave(status)
    return status


_as_program: list = []   # main() is the program's (the command line's), not a call in a process


def _fewer_page_faults() -> None:
    """Before reading a big model, as the program, with glibc: big blocks (a file's bytes, an
    output's text) from the heap rather than each a fresh mapping, and the heap not given back
    to the system as it shrinks, so that memory freed is used again instead of new pages being
    faulted in one by one (at 10^5 nodes, 102,000 page faults instead of 126,000)."""
    try:
        import ctypes
        mallopt = ctypes.CDLL(None).mallopt
    except (OSError, AttributeError, ImportError):   # not glibc: nothing to do
        return
    mallopt(-3, 1 << 30)   # M_MMAP_THRESHOLD: blocks up to 1 GiB from the heap
    mallopt(-1, 1 << 30)   # M_TRIM_THRESHOLD: keep up to 1 GiB of free heap


# Set by ptr al and ptr export once they have read their model: as the program (main() of
# the command line, not a call in a process that goes on), such a command leaves without the
# interpreter's teardown, which frees the whole model object by object (0.13 s of CPU at
# 10^5 nodes, for nothing: the process is ending).
_model_read: list = []


def _leave(status: int) -> None:
    """Flush standard output and error and end the process now (os._exit): what is left to
    do is freeing memory.  If a flush fails (a closed pipe), the ordinary exit reports it."""
    try:
        sys.stdout.flush()
        sys.stderr.flush()
    except (OSError, ValueError):
        return
    os._exit(status)


def _main(argv: list[str] | None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    if argv[:1] == ["help"]:   # `ptr help [COMMAND]`: what --help prints
        argv = [argv[1], "--help"] if len(argv) > 1 and argv[1] in COMMANDS else ["--help"]
    if not argv or (argv[0].startswith("-") and argv[0] not in ("-h", "--help", "--version")):
        argv.insert(0, "repl")  # `ptr --no-arm` is `ptr repl --no-arm`
    args = _plain_files(argv) or _parser(argv[0] if argv[0] in COMMANDS else None).parse_args(argv)
    cmd = args.command or "repl"
    if cmd in ("check", "fmt", "doc"):
        started()   # these import nothing that an interrupt could tear
    try:
        if cmd == "check":
            from pointing.lang.tools import cmd_check
            return cmd_check(args.files, stdout=sys.stdout, stderr=sys.stderr)
        if cmd == "fmt":
            from pointing.lang.tools import cmd_fmt
            return cmd_fmt(args.files, ascii=args.ascii, unicode=args.unicode, check=args.check,
                           stdout=sys.stdout, stderr=sys.stderr)
        if cmd == "al":
            return _cmd_al(args)
        if cmd == "lsp":
            return _cmd_lsp()
        if cmd == "doc":
            from pointing.lang.libdoc import cmd_doc
            return cmd_doc(args.files, output=args.output, stdout=sys.stdout, stderr=sys.stderr)
        if cmd == "export":
            return _cmd_export(args)
        if cmd == "run":
            return _cmd_run(args)
        if cmd == "serve":
            from pointing.runtime.web.server import main as serve_main
            return serve_main(args)
        if cmd == "repl" or cmd is None:
            from pointing.runtime.repl.launch import main as repl_main
            return repl_main(args)
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        return 0
    return 2


def _cmd_lsp() -> int:
    try:
        from pointing.runtime.lsp import main as lsp_main
    except ImportError as e:  # pygls missing: the message names the extra pointing[lsp]
        print(f"ptr lsp: error: {e}", file=sys.stderr)
        return 2
    started()
    return lsp_main()


def cameras(args) -> dict:
    """``--camera NAME=SOURCE`` options: NAME (upper case) → SOURCE.  Raises ValueError for a
    malformed one."""
    out = {}
    for word in getattr(args, "camera", None) or ():
        name, eq, source = word.partition("=")
        if not eq or not name.strip() or not source.strip():
            raise ValueError(f"--camera takes NAME=SOURCE (camera1=/dev/video0), not {word!r}")
        out[name.strip().upper()] = source.strip()
    return out


def arm_spec(args, header=None):
    """The ArmSpec the --arm options (else a journal header's) ask for; None for the default.
    Raises ArmError for a malformed pose."""
    words = {k: getattr(args, k, None) for k in ("arm", "arm_flange", "arm_base", "arm_pointer")}
    if not any(words.values()) and header is not None:
        words = dict(header.arm)
    if not any(words.values()):
        return None
    from pointing.runtime.arms.workcell import ArmSpec
    return ArmSpec.from_options(words.get("arm"), words.get("arm_flange"), words.get("arm_base"),
                                words.get("arm_pointer"))


class _Refused(Exception):
    """A command's input could not be had; its message is printed and ``code`` is the exit."""

    def __init__(self, message: str, code: int):
        super().__init__(message)
        self.message, self.code = message, code


def _read_model(who: str, model: str, units: str | None = None):
    """(world, root, units) of MODEL.json (from ``save``) or MODEL.al, the one reader of
    ``ptr al`` and ``ptr export``. ``units`` converts a saved model (an AL file is read in
    those units; inches when None). A file that cannot be read raises ``_Refused`` with exit
    status 2, a malformed one with 1; a PtrError in an AL file is left to the caller."""
    from pathlib import Path   # only when needed: ptr check starts without it
    from pointing.lang import fileio, model_io
    path = Path(model)
    _model_read.append(True)
    if _as_program:
        _fewer_page_faults()
    if path.suffix.lower() == ".al":
        from pointing.lang.al_reader import read_al
        try:
            text = fileio.read_text(path, "al")
        except fileio.FileProblem as e:
            raise _Refused(f"{who}: {e}", 2) from None
        units = units or "inches"
        world = read_al(text, str(path), units=units)
        return world, world.root, units
    try:
        world, root, saved_units = model_io.load(path)
    except model_io.UnreadableModel as e:
        raise _Refused(f"{who}: {e}", 2) from None
    except model_io.ModelFileError as e:
        raise _Refused(f"{who}: error: {e}", 1) from None
    if units and units != saved_units:
        try:
            model_io.convert_units(world, saved_units, units, str(path))
        except model_io.ModelFileError as e:
            raise _Refused(f"{who}: error: {e}", 1) from None
        return world, root, units
    return world, root, saved_units


def _cmd_al(args) -> int:
    from pointing.lang import fileio, model_io
    from pointing.lang.al import compile_al
    from pointing.lang.errors import PtrError
    import gc
    gc.disable()  # one model read and written: no garbage cycles worth a collection's walk
    try:
        world, root, units = _read_model("ptr al", args.model, args.units)
        started()
        import gc
        gc.freeze()  # the model lives to the end: no collection need walk it again
        if getattr(args, "procedure", False):
            out = _procedure_text(world, args.model, units)
        elif args.system and root is world.root:
            out = _system_al(args.model, units)
        else:
            out = compile_al(world, root, units=units, include_system=args.system)
        if args.system and (getattr(args, "procedure", False) or root is not world.root) \
                and not _holds_system_nodes(world, root):
            why = ("the procedure is the parts' (the system's nodes never move in it)"
                   if getattr(args, "procedure", False) else
                   f"{args.model} is the structure at {root.pname}, not the whole world, and "
                   "the system's own nodes (FIDUCIAL, ARM, POINTER) hang under WORLD")
            print(f"ptr al: warning: --system adds nothing here: {why}; see docs/al.md",
                  file=sys.stderr)
    except _Refused as e:
        print(e.message, file=sys.stderr)
        return e.code
    except PtrError as e:
        print(e.render(), file=sys.stderr)
        return 1
    if args.output:
        try:
            for note in model_io.write_atomic(args.output, out):
                print(f"ptr al: warning: {note}", file=sys.stderr)
        except fileio.FileProblem as e:
            print(f"ptr al: {e}", file=sys.stderr)
            return 2
    else:
        sys.stdout.write(out)
    return 0


def _system_al(model: str, units: str) -> str:
    """``ptr al --system MODEL`` of a whole world: the declarations a session writes with the
    system's own nodes, FIDUCIAL, ARM and POINTER, where a session that loads MODEL has them
    (the default simulated workcell: the scene's fiducial, ARM at the arm's rest pose, POINTER
    the tip of the model's calibration if it holds one, else the pointer as built).  A saved
    model holds none of them (they belong to a session), so this starts one, with Drake."""
    from pointing.lang import ast as A
    from pointing.lang.al import compile_al
    from pointing.lang.errors import PtrError
    from pointing.runtime.session import Session

    def warn(e: PtrError) -> None:
        print(e.render(), file=sys.stderr, flush=True)

    said: list[str] = []     # load's notes ("loaded 3 parts …") are not the output
    session = Session(arm="default", out=said.append, note=said.append, warn=warn)
    try:
        session.run(A.Set("units", units))
        session.run(A.Load(model))
        return compile_al(session.world, session.world.root, units=session.units,
                          include_system=True)
    finally:
        session.close()


def _holds_system_nodes(world, root) -> bool:
    from pointing.lang.tree import SYSTEM
    return any(n.flags & SYSTEM for n, _ in world.walk(root) if n is not world.root)


def _procedure_text(world, model: str, units: str) -> str:
    """``ptr al --procedure``: the AL program of a saved model's steps (no Drake)."""
    from pointing.lang.procedure import compile_procedure
    steps = getattr(world, "steps", ())
    if len(steps) < 1:
        raise _Refused(f"ptr al: error: {model} holds no steps (record them with step NAME in "
                       "a session, then save WORLD)", 1)
    return compile_procedure(list(steps), units)


def _cmd_export(args) -> int:
    from pointing.lang import exports
    from pointing.lang.errors import NOWHERE, PtrError
    try:
        world, root, units = _read_model("ptr export", args.model)
        started()
        if args.output:
            try:
                count = exports.export_file(world, root, args.to, args.output, units)
            except exports.ExportWriteError as e:
                print(f"ptr export: {e.message}", file=sys.stderr)
                return 2
            for note in count.notes:
                print(f"ptr export: note: {note}", file=sys.stderr)
            print(f"ptr export: wrote {exports.dialect(args.to).description} ({count} frame"
                  f"{'s' if count != 1 else ''}) to {args.output}", file=sys.stderr)
            return 0
        if not exports.dialect(args.to).text:
            print(f"ptr export: a {args.to} export is a {exports.dialect(args.to).description}: a "
                  f"folder, not text, so it cannot go to standard output; name the folder with -o "
                  f"(ptr export {args.model} --to {args.to} -o cell_{args.to})", file=sys.stderr)
            return 2
        out = exports.export_text(world, root, args.to, units)
    except _Refused as e:
        print(e.message, file=sys.stderr)
        return e.code
    except PtrError as e:
        print(f"ptr export: {e.render()}" if e.pos is NOWHERE else e.render(), file=sys.stderr)
        return 1
    sys.stdout.write(out)
    return 0


def _live_arm(args, who: str):
    """``--robot``: (the live arm, its 3-D view's address); (None, None) without --robot;
    (False, None) after printing why it cannot be had."""
    if not getattr(args, "robot", None):
        return None, None
    if args.no_arm:
        print(f"{who}: --robot and --no-arm contradict each other", file=sys.stderr)
        return False, None
    from pointing.runtime.arms.base import ArmError
    from pointing.runtime.arms.franka import connect
    print(f"connecting to the robot ({args.robot})…", file=sys.stderr, flush=True)
    try:
        return connect(args.robot, scene=args.scene, arm_spec=arm_spec(args),
                       view=bool(args.view))
    except ArmError as e:
        print(f"{who}: {e}", file=sys.stderr)
        return False, None


def drive_live(session, url: str | None, *, allow_motion: bool) -> None:
    """Hook a session to a live robot for a script: ``free`` waits for Enter on the terminal;
    a computer-made motion is announced and made only with ``allow_motion``."""
    from pointing.runtime.arms.franka import terminal_wait
    session.view_url = url
    session.jog_hook = terminal_wait("guide the arm by hand (the guiding buttons at the flange), "
                                     "then press Enter when it is there (stop arm)")

    def announce(plan) -> bool:
        print(f"moving: the robot will {plan.text} (Ctrl-C stops it)", file=sys.stderr,
              flush=True)
        return True
    session.confirm = announce if allow_motion else None


def _cmd_run(args) -> int:
    from pathlib import Path   # only when needed: ptr check starts without it
    from pointing.lang.errors import PtrError
    from pointing.lang.tools import Unreadable, read_script
    try:
        name, text = read_script(args.file)
    except Unreadable as e:
        print(f"ptr run: {e}", file=sys.stderr)
        return 2
    base = Path.cwd() if args.file == "-" else Path(args.file).resolve().parent
    from pointing.lang.parser import parse
    import gc
    try:
        program = parse(text, name)
    except PtrError as e:
        print(e.render(), file=sys.stderr)
        return 1
    # The program lives to the end of the run: no collection need walk it (the parser made it
    # with the collector off, so the first collection after it would walk every node).
    gc.freeze()
    checked = not (args.no_check or args.keep_going)
    if checked:
        # Find the mistakes that any run would meet before the arm moves at all.
        from pointing.lang.checker import check_program
        # on a live robot (--robot) each free waits for the person: nothing need be queued
        problems = check_program(program, base_dir=base, search_path=[Path(d) for d in args.lib],
                                 person=bool(getattr(args, "robot", None)))
        for p in problems:
            print(p.render(), file=sys.stderr)
        errs = [p for p in problems if p.severity == "error"]
        if errs:
            print(f"{name}: {len(errs)} error{'s' if len(errs) != 1 else ''} found by the check; "
                  "nothing was run (--no-check runs it anyway)", file=sys.stderr)
            return 1
    gc.freeze()  # and what the check made
    from pointing.runtime.session import Session

    def out(text: str) -> None:
        print(text, flush=True)

    def warn(e: PtrError) -> None:
        print(e.render(), file=sys.stderr, flush=True)

    def on_error(e: PtrError) -> None:
        print(e.render(), file=sys.stderr, flush=True)

    live, live_url = _live_arm(args, "ptr run")
    if live is False:
        return 2
    try:
        cams = cameras(args)
    except ValueError as e:
        print(f"ptr run: {e}", file=sys.stderr)
        return 2
    try:
        arm, tree_view = live, None
        if live is None and not args.no_arm:
            from pointing.runtime.view import simulated_arm
            arm, tree_view = simulated_arm(args.scene, arm_spec(args), view=bool(args.view))
        session = Session(arm=arm, out=out, cameras=cams, warn=warn, tree_view=tree_view,
                          search_path=[Path(d) for d in args.lib], base_dir=base)
    except PtrError as e:
        print(e.render(), file=sys.stderr)
        return 2
    except Exception as e:
        if type(e).__name__ == "ArmError":
            print(f"ptr run: cannot load the scene: {e}", file=sys.stderr)
            return 2
        raise
    started()
    if live is not None:
        drive_live(session, live_url, allow_motion=args.allow_motion)
    if session.view_url:
        print(f"the 3-D view is at {session.view_url}", file=sys.stderr, flush=True)
    errors = session.run_program(program, keep_going=args.keep_going, on_error=on_error)
    status = _finish_run(args, session, name, errors, checked)
    if session.view_url:
        _hold_view(session.view_url, terminal=sys.stdin.isatty() and args.file != "-")
    return status


def _hold_view(url: str, *, terminal: bool) -> None:
    """``ptr run --view``: the script has run; the 3-D view stays open for looking at until
    the person closes it: Enter on a terminal, else Ctrl-C (or a SIGTERM)."""
    if terminal:
        try:
            input("press Enter (or Ctrl-C) to close the 3-D view ")
        except (EOFError, KeyboardInterrupt):
            pass
        return
    import signal

    def stop(signum, frame):
        raise KeyboardInterrupt
    old = signal.signal(signal.SIGTERM, stop)
    try:   # a Ctrl-C from here on closes the view (the message is in the try: it may come soon)
        print(f"the script has run; the 3-D view stays open at {url} until Ctrl-C",
              file=sys.stderr, flush=True)
        while True:
            signal.pause()
    except KeyboardInterrupt:
        pass
    finally:
        signal.signal(signal.SIGTERM, old)
    print("closed the 3-D view", file=sys.stderr, flush=True)


def _finish_run(args, session, name: str, errors: int, checked: bool) -> int:
    """After a script: the warnings, the final writes (--al, --save, --export), the status."""
    from pointing.lang.errors import PtrError
    leftover = len(session.queue)
    if leftover and not checked:
        print(f"{name}: warning: {leftover} hand action(s) queued but never carried out "
              "(no free or joy after them)", file=sys.stderr)
    from pointing.lang import ast as A
    finals = [A.Al(args.al) if args.al else None, A.Save(args.save) if args.save else None]
    finals += [A.Export(fmt, path) for fmt, path in args.export]
    for write in finals:  # the whole final model
        if write is not None:
            try:
                session.run(A.Assign("N", A.Name(("WORLD",))))
                session.run(write)
            except PtrError as e:
                print(e.render(), file=sys.stderr)
                return 1
    if errors:
        if args.keep_going:
            print(f"{name}: {errors} error{'s' if errors != 1 else ''}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
