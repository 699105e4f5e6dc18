"""Run a launch script under the real bash, contained, with recording stand-ins (docs/targ.md).

`trace_script(script, args)` copies the script's mission folder into a scratch folder and runs
the script there with bash, its standard input `/dev/null`, `HOME` and `TMPDIR` inside the scratch
folder, a time limit, and a `PATH` whose first folder holds stand-ins:

* `nsplug`: records its arguments and working directory, then really expands through
  `ivpc nsplug` (so the script's later steps find the files);
* `pickpos`: records, and prints what today's pickpos prints (`ivpc pickpos`, seeded);
* `nspatch`: recorded; ivpc does not reproduce it (its target file is not made; reported);
* every MOOS-IvP program a launch script may start or query (pAntler, MOOSDB, uMAC, ktm, uPokeDB,
  xlaunch.sh, the apps, ...), `sleep`, terminals and network tools: inert (print nothing, exit 0)
  and recorded; `ipaddrs.sh` prints `localhost`;
* a command found nowhere runs as a script of the mission folder when it is one there (a lab's
  own `get_heron_info.sh`), else it is recorded as not found (exit 127, as bash does);
* `read` from the script's standard input is recorded (it gets end of input).

Containment. Where Linux allows it without privileges (`unshare` with user namespaces), the script
runs in its own user, mount, network and pid namespaces: every mount is read-only except the
scratch folder, there is no network, and every process it started dies at the time limit. That is
guaranteed. Without namespaces the run is best-effort: the same scratch copy, environment and
time limit (the script's process group is killed), and the user's folder is compared before and
after, so a write outside the copy is detected and reported, not prevented.
"""

from __future__ import annotations

import os
import re
import shlex
import shutil
import signal
import stat
import subprocess
import sys
import tempfile
import threading
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from functools import cache
from pathlib import Path

DEFAULT_TIME_LIMIT = 60.0
NsplugCommand = Callable[[list[str]], int]  # `ivpc nsplug ARGV` run in this process: its exit status
COPY_FILE_LIMIT = 20_000
COPY_BYTE_LIMIT = 500 * 1024 * 1024

# Programs of a MOOS-IvP install a launch script may start or query: inert, recorded stand-ins.
MOOS_PROGRAMS: tuple[str, ...] = tuple(
    "MOOSDB pAntler pLogger pShare pScheduler pMOOSBridge uMS uPoke uXMS uTimerScript uMAC uMACView "
    "uPokeDB uQueryDB uProcessWatch uLoadWatch uMemWatch uHelmScope uPlotViewer uFunctionVis uCommand "
    "uTermCommand uMayFinish uSimMarine uSimMarineV22 uSimMarineV23 uFldNodeBroker uFldShoreBroker "
    "uFldNodeComms uFldMessageHandler uFldCollisionDetect uFldCollObDetect uFldObstacleSim uFldPathCheck "
    "uFldScope uFldBeaconRangeSensor uFldContactRangeSensor uFldGenericSensor uFldDelve pHelmIvP pMarinePID "
    "pMarinePIDV22 pNodeReporter pMarineViewer pBasicContactMgr pContactMgrV20 pHostInfo pObstacleMgr "
    "pMissionEval pMissionHash pRealm pXRelay pEchoVar pDeadManPost pAutoPoke pMapMarkers pSearchGrid "
    "pSpoofNode iSay iBlinkStick iRemote alogview alogcat alogclip aloggrep alogrm alogsort alogsplit "
    "alogscan alogpare alogiter alogmhash alogeval alogcheck alogtm alogavg alogbin alogcd alogeplot "
    "aloghelm alogload alogpick alogtest gen_obstacles gen_moos_app geoview ffview zaic_hdg zaic_hleq "
    "zaic_peak zaic_spd zaic_vect bhv2graphviz mhash_gen nzero pluck projfield projpt tagrep bweb "
    "ktm mykill mykill.sh zkill.sh xlaunch.sh xlaunch_aux.sh mhash_send.sh mhash_query.sh mtop.sh rapps.sh "
    "sleep xterm konsole gnome-terminal xdg-open open sudo ssh scp rsync curl wget nc ping killall pkill".split()
)
# Helpers that print a value: what their stand-in prints.
HELPER_OUTPUT = {"ipaddrs.sh": "localhost"}
STANDINS = ("nsplug", "pickpos", "nspatch")
RESERVED_ENV = frozenset({"PATH", "HOME", "TMPDIR", "PWD", "SHELL", "BASH_ENV", "ENV"})
_TARG_NAME = re.compile(r"^targ_.+\.(moos|bhv)$")


@dataclass
class Call:
    """One program the script ran through a stand-in (or looked for and did not find)."""

    program: str
    argv: list[str]
    cwd: str  # in the user's folder (the scratch path mapped back)
    kind: str  # nsplug | pickpos | nspatch | inert | helper | script | notfound | read
    status: int | None = None
    output: str = ""  # what a pickpos/helper stand-in printed
    where: str = ""  # file:line of the command in the script that ran it (user path; "" if unknown)
    scratch_cwd: str = ""
    pid: str = ""

    def command(self) -> str:
        return " ".join(shlex.quote(a) for a in [self.program, *self.argv])


@dataclass
class Trace:
    script: str  # the user's script (absolute)
    args: list[str]  # what the script ran with
    root: str  # the user's folder that was copied
    calls: list[Call] = field(default_factory=list)
    status: int | None = None  # bash's exit status (negative: killed by that signal)
    timed_out: bool = False
    isolated: bool = False  # namespaces (guaranteed) or best-effort
    stdout: str = ""
    stderr: str = ""
    written: list[str] = field(default_factory=list)  # files the script made or changed (root-relative)
    written_lines: dict[str, list[str]] = field(default_factory=dict)  # small text files among them
    outside: list[str] = field(default_factory=list)  # writes outside the copy (detected or blocked)
    error: str = ""  # the trace could not run at all
    just_make: str = ""  # the option added to make only the targ files
    scratch: str = ""  # kept when asked (ivpc run uses the files there)
    work: str = ""  # the copy of `root` inside `scratch`

    def nsplug_calls(self) -> list[Call]:
        return [c for c in self.calls if c.kind == "nsplug"]

    def killed_its_group(self) -> bool:
        """Whether the script ended by signalling a process group (`kill -- -$$`), as MOOS-IvP
        launch scripts do to stop what they started: a death by signal is then its normal end."""
        return any(c.kind == "kill" and any(re.fullmatch(r"-[0-9]+", a) for a in c.argv) for c in self.calls)

    def launches(self) -> list[Call]:
        """What the script would have started: the inert MOOS-IvP programs it ran."""
        return [c for c in self.calls if c.kind == "inert" and c.program not in ("sleep",)]

    def to_scratch(self, path: str) -> str:
        """A path of the user's folder as it is in the scratch copy."""
        rel = os.path.relpath(os.path.abspath(path), self.root)
        return os.path.normpath(os.path.join(self.work, rel))


# ---- the static reading: which options a script accepts ------------------------------------------

_OPTION = re.compile(r"""["']?(--?[A-Za-z][A-Za-z0-9_-]*=?)["']?""")
_COMPARE = re.compile(r"""=\s*["'](--?[A-Za-z][A-Za-z0-9_-]*=?)["']|(?:^|[\s|(])(--?[A-Za-z][A-Za-z0-9_-]*=?\*?)(?=[|)])""")
JUST_MAKE_OPTIONS = ("--just_make", "--just_build", "--justmake", "--just-make", "-j", "-jm")


def script_options(text: str) -> list[str]:
    """The options a script's argument loop compares its arguments with (`"${ARGI}" = "--amt="`,
    `--help|-h)`), in order of appearance: what the script accepts, read without running it."""
    found: list[str] = []
    for line in text.splitlines():
        code = line.split("#", 1)[0] if not line.lstrip().startswith("#") else ""
        for match in _COMPARE.finditer(code):
            option = (match.group(1) or match.group(2) or "").rstrip("*")
            if option and option not in found:
                found.append(option)
    return found


def just_make_option(text: str) -> str:
    """The script's "only make the targ files" option, when it has one."""
    options = script_options(text)
    for candidate in JUST_MAKE_OPTIONS:
        if candidate in options:
            # prefer the long spelling the script also accepts
            return candidate
    return ""


# ---- the scratch folder --------------------------------------------------------------------------

def choose_root(script: str) -> str:
    """The folder to copy: the script's folder, or an ancestor (up to three levels) holding a
    file the script names that its own folder lacks (`source ${MISSIONS_DIR}/run_monte_carlo.sh`)."""
    folder = os.path.dirname(os.path.abspath(script))
    try:
        text = Path(script).read_text(errors="replace")
    except OSError:
        return folder
    names = set(re.findall(r"[A-Za-z0-9_.-]+\.(?:sh|moos|bhv|txt|def|plug)\b", text))
    names = {n for n in names if not os.path.exists(os.path.join(folder, n))}
    root = folder
    current = folder
    for _ in range(3):
        parent = os.path.dirname(current)
        if parent == current:
            break
        current = parent
        if any(os.path.isfile(os.path.join(current, n)) for n in names):
            root = current
    return root


class CopyTooLarge(Exception):
    pass


def _copy_tree(source: str, target: str) -> None:
    files = 0
    size = 0

    def ignore(directory: str, names: list[str]) -> set[str]:
        nonlocal files, size
        skipped = {n for n in names if n in (".git", ".svn", "__pycache__", ".venv")}
        for name in names:
            if name in skipped:
                continue
            path = os.path.join(directory, name)
            try:
                info = os.lstat(path)
            except OSError:
                skipped.add(name)
                continue
            if stat.S_ISREG(info.st_mode):
                files += 1
                size += info.st_size
            elif not stat.S_ISDIR(info.st_mode) and not stat.S_ISLNK(info.st_mode):
                skipped.add(name)  # fifos, sockets, devices
        if files > COPY_FILE_LIMIT or size > COPY_BYTE_LIMIT:
            raise CopyTooLarge(f"more than {COPY_FILE_LIMIT} files or {COPY_BYTE_LIMIT // 2**20} MiB")
        return skipped

    shutil.copytree(source, target, symlinks=True, ignore=ignore)


def _snapshot(root: str) -> dict[str, tuple[int, int, int]]:
    """path -> (size, mtime_ns, inode) of every file under `root` (for the before/after compare)."""
    out: dict[str, tuple[int, int, int]] = {}
    for directory, dirs, names in os.walk(root):
        dirs[:] = [d for d in dirs if d not in (".git", ".svn")]
        for name in names:
            path = os.path.join(directory, name)
            try:
                info = os.lstat(path)
            except OSError:
                continue
            out[os.path.relpath(path, root)] = (info.st_size, info.st_mtime_ns, info.st_ino)
    return out


# ---- stand-ins -----------------------------------------------------------------------------------

def _record(kind: str) -> str:
    """Shell text appending one call record (NUL-separated fields) to the trace log."""
    return f'printf \'%s\\0\' call "$$" {kind} "${{0##*/}}" "$PWD" "$IVPC_CALLER" "$#" "$@" >> "$IVPC_TRACE_LOG"\n'


def _standin_text(name: str, bash: str) -> str:
    head = f"#!{bash}\n# ivpc trace stand-in for {name} (docs/targ.md)\n"
    if name in ("nsplug", "pickpos"):
        # served by the tracing process (ivpc nsplug / ivpc pickpos, already loaded): the request
        # in a file, its name through the trace's FIFO, the exit status back through our own FIFO
        return head + _record(name) + (
            'q="$IVPC_TRACE_DIR/q.$$"\n'
            'mkfifo "$q.r" || exit 70\n'
            f'printf \'%s\\0\' {name} "$PWD" "$@" > "$q.req"\n'
            'printf \'%s\\n\' "$q" > "$IVPC_TRACE_FIFO"\n'
            'read -r st < "$q.r"\n'
            'cat "$q.out" 2>/dev/null\n'
            'rm -f "$q.r" "$q.req" "$q.out"\n'
            'exit "${st:-70}"\n'
        )
    if name == "nspatch":
        return head + _record("nspatch") + "exit 0\n"
    if name in HELPER_OUTPUT:
        value = HELPER_OUTPUT[name]
        return head + _record("helper") + f"printf '%s\\n' {shlex.quote(value)}\nexit 0\n"
    return head + _record("inert") + "exit 0\n"


# Exported to every bash the script starts: a command found nowhere, and `read` on the script's stdin.
_NOT_FOUND = r"""() {
  local here f
  for here in "$IVPC_TRACE_SCRIPT_DIR" "$IVPC_TRACE_ROOT"; do
    f="$here/$1"
    if [ -n "$here" ] && [ -f "$f" ]; then
      printf '%s\0' call "$BASHPID" script "$1" "$PWD" "${BASH_SOURCE[1]}:${BASH_LINENO[0]}" "$(($# - 1))" "${@:2}" >> "$IVPC_TRACE_LOG"
      "$IVPC_BASH" "$f" "${@:2}"
      return $?
    fi
  done
  printf '%s\0' call "$BASHPID" notfound "$1" "$PWD" "${BASH_SOURCE[1]}:${BASH_LINENO[0]}" "$(($# - 1))" "${@:2}" >> "$IVPC_TRACE_LOG"
  printf '%s: %s: command not found\n' "${0##*/}" "$1" >&2
  return 127
}"""
_READ = r"""() {
  case " $* " in *" -u "*) builtin read "$@"; return $? ;; esac
  if [ /dev/stdin -ef /dev/null ]; then
    printf '%s\0' call "$BASHPID" read read "$PWD" "${BASH_SOURCE[1]}:${BASH_LINENO[0]}" "$#" "$@" >> "$IVPC_TRACE_LOG"
  fi
  builtin read "$@"
}"""

# The stand-ins learn which line of which script called them (bash tells a function, not a program).
_CALLER = r"""() { IVPC_CALLER="${BASH_SOURCE[1]}:${BASH_LINENO[0]}" command NAME "$@"; }"""
_KILL = r"""() {
  if [ -z "$__IVPC_KILL_SEEN" ]; then
    __IVPC_KILL_SEEN=1
    printf '%s\0' call "$BASHPID" kill kill "$PWD" "${BASH_SOURCE[1]}:${BASH_LINENO[0]}" "$#" "$@" >> "$IVPC_TRACE_LOG"
  fi
  builtin kill "$@"
}"""

# Runs first inside the namespaces: every mount read-only except the scratch folder, then the
# script in a nested user namespace (its own uid again; the mounts it cannot remount) and session.
# This shell stays the namespace's init (it reaps what the script leaves behind; when it exits,
# everything still running in the namespace is killed).
_PRELUDE = r"""S="$1"; W="$2"; U="$3"; G="$4"; shift 4
while read -r _ _ _ _ mp rest; do
  fs=${rest#* - }; fs=${fs%% *}
  [ "$fs" = proc ] && continue
  mount -o remount,bind,ro "${mp//\\040/ }" 2>/dev/null
done < /proc/self/mountinfo
mount --bind "$S" "$S" && mount -o remount,bind,rw "$S" || { echo "ivpc trace: cannot set up the scratch mount" >&2; exit 96; }
cd "$W" || exit 96
set -m  # the script in a process group of its own, as a terminal runs it (`kill -- -$$` works)
unshare --user --map-user="$U" --map-group="$G" -- "$@" &
wait $!
st=$?
# what the script left running in the background (a stand-in still recording) gets up to a second
for _ in 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20; do
  n=0; for p in /proc/[0-9]*; do n=$((n + 1)); done
  [ "$n" -le 1 ] && break
  sleep 0.05
done
exit $st
"""


class _Server:
    """Answers the nsplug and pickpos stand-ins from this process (ivpc is already loaded: a
    stand-in costs milliseconds, not a Python start). Nothing is written outside the scratch
    folder: an nsplug or pickpos output that would land elsewhere is refused and reported."""

    def __init__(self, folder: str, scratch: str, seed: int, nsplug: NsplugCommand | None) -> None:
        self.nsplug = nsplug
        self.fifo = os.path.join(folder, "requests")
        self.scratch = os.path.realpath(scratch)
        self.seed = seed
        self.results: dict[str, tuple[int, str]] = {}  # stand-in pid -> (status, what it printed)
        self.refused: list[str] = []
        os.mkfifo(self.fifo, 0o600)
        self.fd = os.open(self.fifo, os.O_RDWR)  # never blocks, never sees end of file
        self.thread = threading.Thread(target=self._loop, name="ivpc-trace-server", daemon=True)
        self.stopping = False
        self.thread.start()

    def stop(self) -> None:
        self.stopping = True
        os.write(self.fd, b"stop\n")
        self.thread.join(timeout=30)
        os.close(self.fd)

    def _loop(self) -> None:
        pending = b""
        while True:
            chunk = os.read(self.fd, 4096)
            pending += chunk
            while b"\n" in pending:
                line, pending = pending.split(b"\n", 1)
                request = line.decode("utf-8", errors="surrogateescape")
                if request == "stop":
                    return
                try:
                    self._answer(request)
                except Exception as exc:  # never leave a stand-in waiting
                    self._reply(request, 3, f"ivpc trace: internal error: {exc}\n".encode())

    def _inside(self, cwd: str, path: str) -> bool:
        target = os.path.realpath(os.path.join(cwd, path))
        return target == self.scratch or target.startswith(self.scratch + os.sep)

    def _answer(self, q: str) -> None:
        if not self._inside("/", q + ".req"):
            return
        fields = Path(q + ".req").read_bytes().split(b"\0")
        if fields and fields[-1] == b"":
            fields.pop()
        kind, cwd, *argv = (f.decode("utf-8", errors="surrogateescape") for f in fields)
        if kind == "nsplug":
            status, output = self._nsplug(cwd, argv)
        else:
            status, output = self._pickpos(cwd, argv)
        self._reply(q, status, output)

    def _reply(self, q: str, status: int, output: bytes) -> None:
        pid = q.rsplit(".", 1)[-1]
        self.results[pid] = (status, output.decode("utf-8", errors="replace"))
        # the script owns the scratch folder: never follow a link it put there
        try:
            if os.path.lexists(q + ".out"):
                os.unlink(q + ".out")
            out = os.open(q + ".out", os.O_WRONLY | os.O_CREAT | os.O_EXCL | os.O_NOFOLLOW, 0o600)
            try:
                os.write(out, output)
            finally:
                os.close(out)
        except OSError:
            pass
        deadline = time.monotonic() + 30
        while time.monotonic() < deadline and not self.stopping:
            try:
                fd = os.open(q + ".r", os.O_WRONLY | os.O_NONBLOCK | os.O_NOFOLLOW)
            except OSError:  # no reader yet (ENXIO), or the stand-in is gone
                if not os.path.exists(q + ".r"):
                    return
                time.sleep(0.005)
                continue
            try:
                if stat.S_ISFIFO(os.fstat(fd).st_mode):
                    os.write(fd, f"{status}\n".encode())
            finally:
                os.close(fd)
            return

    def _refuse(self, what: str, path: str) -> tuple[int, bytes]:
        target = os.path.realpath(path)
        self.refused.append(target)
        return 1, f"ivpc trace: {what} would write {target}, outside the scratch copy; not written\n".encode()

    def _nsplug(self, cwd: str, argv: list[str]) -> tuple[int, bytes]:
        import io

        # nsplug's output file is its second argument (options may come first; -t writes none)
        positional = [a for a in argv[:2] if not a.startswith("-")]
        if "-t" not in argv and "--terminal" not in argv and len(positional) == 2 and not self._inside(cwd, positional[1]):
            return self._refuse("nsplug", os.path.join(cwd, positional[1]))
        if not self._inside("/", cwd):
            return self._refuse("nsplug (run from a folder outside the copy)", cwd)
        if self.nsplug is None:  # no command given: `ivpc nsplug` in a process of its own
            done = subprocess.run([sys.executable, "-m", "ivpc", "nsplug", *argv], cwd=cwd, stdin=subprocess.DEVNULL,
                                  capture_output=True)
            return done.returncode, done.stdout
        buffer = io.BytesIO()
        stdout = io.TextIOWrapper(buffer, encoding="utf-8", errors="surrogateescape", write_through=True)
        saved = os.getcwd(), sys.stdout, sys.stdin
        try:
            os.chdir(cwd)
            sys.stdout, sys.stdin = stdout, io.StringIO("")
            status = self.nsplug(argv)
        finally:
            os.chdir(saved[0])
            sys.stdout, sys.stdin = saved[1], saved[2]
        stdout.flush()
        return status, buffer.getvalue()

    def _pickpos(self, cwd: str, argv: list[str]) -> tuple[int, bytes]:
        from ivpc.fleet.pickpos import pickpos

        for arg in argv:
            if arg.startswith("--file=") and not self._inside(cwd, arg[len("--file="):]):
                return self._refuse("pickpos", os.path.join(cwd, arg[len("--file="):]))
        lines, status = pickpos(argv, seed=self.seed, cwd=cwd)
        return status, "".join(line + "\n" for line in lines).encode("utf-8")


@cache
def namespaces_available() -> bool:
    """Whether this machine lets an unprivileged process make the namespaces the trace uses."""
    if os.environ.get("IVPC_TRACE_NO_NAMESPACES") or shutil.which("unshare") is None:
        return False
    with tempfile.TemporaryDirectory(prefix="ivpc-probe-") as folder:
        prelude = os.path.join(folder, "prelude.sh")
        Path(prelude).write_text(_PRELUDE)
        try:
            done = subprocess.run(
                ["unshare", "-Urmnpf", "--mount-proc", "bash", prelude, folder, folder, str(os.getuid()),
                 str(os.getgid()), "bash", "-c", "touch ok"],
                stdin=subprocess.DEVNULL, capture_output=True, timeout=20,
            )
        except (OSError, subprocess.SubprocessError):
            return False
        return done.returncode == 0 and os.path.exists(os.path.join(folder, "ok"))


def _system_path() -> str:
    """The folders of bash and the coreutils, without any that holds a MOOS-IvP install."""
    keep = []
    for folder in ("/usr/local/bin", "/usr/bin", "/bin"):
        if not os.path.isdir(folder) or any(os.path.exists(os.path.join(folder, p)) for p in ("MOOSDB", "pAntler", "pHelmIvP")):
            continue
        keep.append(folder)
    return os.pathsep.join(keep)


def _shebang_options(text: str) -> list[str]:
    """`#!/bin/bash -e` -> ["-e"]: the options the user's `./launch.sh` would run with."""
    first = text.split("\n", 1)[0]
    if not first.startswith("#!"):
        return []
    words = first[2:].split()
    if words and os.path.basename(words[0]) == "env":
        words = words[1:]
    if not words or os.path.basename(words[0]) not in ("bash", "sh"):
        return []
    return [w for w in words[1:] if re.fullmatch(r"[-+][a-zA-Z]+|-o|pipefail|errexit|nounset", w)]


def _parse_log(data: bytes, trace: Trace, scratch_work: str) -> None:
    fields = data.split(b"\0")
    if fields and fields[-1] == b"":
        fields.pop()
    text = [f.decode("utf-8", errors="surrogateescape") for f in fields]
    i = 0

    def user_path(path: str) -> str:
        rel = os.path.relpath(path, scratch_work)
        return os.path.normpath(os.path.join(trace.root, rel)) if not rel.startswith("..") else path

    def user_text(value: str) -> str:
        """The copy's absolute paths inside a value (`${MISSIONS_DIR}/meta_shoreside.moos`) as the
        user's folder's."""
        if scratch_work not in value:
            return value
        return re.sub(re.escape(scratch_work) + r"(?=$|[/:;,\s\"'=}])", lambda _: trace.root, value)

    while i < len(text):
        tag = text[i]
        if tag == "call" and i + 6 < len(text):
            pid, kind, program, cwd, where = text[i + 1 : i + 6]
            try:
                count = int(text[i + 6])
            except ValueError:
                break
            argv = [user_text(a) for a in text[i + 7 : i + 7 + count]]
            i += 7 + count
            file, _, line = where.rpartition(":")
            if file:
                where = f"{user_path(os.path.join(cwd, file))}:{line}"
            call = Call(program=program, argv=argv, cwd=user_path(cwd), kind=kind, scratch_cwd=cwd, pid=pid, where=where)
            trace.calls.append(call)
        else:
            break  # a torn record (the script was killed while writing one): stop there


def _tail(text: str, lines: int = 20) -> str:
    return "\n".join(text.rstrip("\n").split("\n")[-lines:])


def trace_script(
    script: str,
    args: list[str] | None = None,
    *,
    time_limit: float = DEFAULT_TIME_LIMIT,
    add_just_make: bool = True,
    root: str | None = None,
    keep: bool = False,
    pickpos_seed: int = 1,
    isolate: bool | None = None,
    env: dict[str, str] | None = None,
    nsplug: NsplugCommand | None = None,
) -> Trace:
    """Run `script` with `args` in a scratch copy of its folder (see the module doc). The scratch
    folder is removed afterwards unless `keep` (then `Trace.scratch` names it; the caller removes
    it with `remove_scratch`). `nsplug` is `ivpc nsplug`'s command function (`ivpc.commands.nsplug.run`,
    which the commands pass in: this stage does not import them); without it each nsplug call
    starts `python -m ivpc nsplug`."""
    script = os.path.abspath(script)
    args = list(args or [])
    root = os.path.abspath(root) if root else choose_root(script)
    trace = Trace(script=script, args=args, root=root)
    reserved = [n for n in (env or {}) if n in RESERVED_ENV or n.startswith(("IVPC_", "BASH_FUNC_"))]
    if reserved:
        trace.error = f"the trace sets {reserved[0]} itself; it cannot be given with --env"
        return trace
    try:
        text = Path(script).read_text(errors="replace")
    except OSError as exc:
        trace.error = f"cannot read {script}: {exc.strerror or exc}"
        return trace
    bash = shutil.which("bash", path=_system_path()) or shutil.which("bash")
    if bash is None:
        trace.error = "bash is not installed: the trace runs the launch script under bash"
        return trace
    if add_just_make:
        option = just_make_option(text)
        if option and option not in args:
            trace.just_make = option
            args = [option, *args]
            trace.args = args
    isolated = namespaces_available() if isolate is None else (isolate and namespaces_available())
    trace.isolated = isolated
    scratch = tempfile.mkdtemp(prefix="ivpc-trace-")
    trace.scratch = scratch
    try:
        _run(trace, text, bash, scratch, time_limit, pickpos_seed, isolated, env or {}, nsplug)
    finally:
        if not keep:
            remove_scratch(trace)
    return trace


def remove_scratch(trace: Trace) -> None:
    if trace.scratch:
        shutil.rmtree(trace.scratch, ignore_errors=True)
        trace.scratch = ""


def _run(
    trace: Trace, text: str, bash: str, scratch: str, time_limit: float, seed: int, isolated: bool,
    extra_env: dict[str, str], nsplug: NsplugCommand | None,
) -> None:
    work = os.path.join(scratch, "work", os.path.basename(trace.root) or "root")
    trace.work = work
    try:
        _copy_tree(trace.root, work)
    except CopyTooLarge as exc:
        trace.error = f"{trace.root} is too large to copy for the trace ({exc}); give the mission folder with --root"
        return
    except (OSError, shutil.Error) as exc:
        trace.error = f"cannot copy {trace.root} for the trace: {exc}"
        return
    before = _snapshot(trace.root)
    copied = _snapshot(work)
    bin_dir = os.path.join(scratch, "bin")
    home = os.path.join(scratch, "home")
    tmp = os.path.join(scratch, "tmp")
    meta = os.path.join(scratch, "ivpc")
    for folder in (bin_dir, home, tmp, meta):
        os.makedirs(folder)
    for name in (*STANDINS, *HELPER_OUTPUT, *MOOS_PROGRAMS):
        path = os.path.join(bin_dir, name)
        Path(path).write_text(_standin_text(name, bash))
        os.chmod(path, 0o755)
    log = os.path.join(meta, "calls.log")
    Path(log).write_bytes(b"")
    script_in_copy = trace.to_scratch(trace.script)
    script_dir = os.path.dirname(script_in_copy)
    env = {
        "PATH": os.pathsep.join([bin_dir, _system_path()]),
        "HOME": home,
        "TMPDIR": tmp,
        "PWD": script_dir,
        "LANG": os.environ.get("LANG", "C.UTF-8"),
        "USER": os.environ.get("USER", "user"),
        "LOGNAME": os.environ.get("LOGNAME", os.environ.get("USER", "user")),
        "SHELL": bash,
        "TERM": "dumb",
        "IVPC_TRACE_LOG": log,
        "IVPC_TRACE_SCRIPT_DIR": script_dir,
        "IVPC_TRACE_ROOT": work,
        "IVPC_BASH": bash,
        "IVPC_TRACE_DIR": meta,
        "IVPC_TRACE_FIFO": os.path.join(meta, "requests"),
        "BASH_FUNC_command_not_found_handle%%": _NOT_FOUND,
        "BASH_FUNC_read%%": _READ,
        "BASH_FUNC_kill%%": _KILL,
        **{f"BASH_FUNC_{name}%%": _CALLER.replace("NAME", name) for name in (*STANDINS, "pAntler", "uMAC")},
    }
    env.update(extra_env)
    command = [bash, *_shebang_options(text), script_in_copy, *trace.args]
    if isolated:
        prelude = os.path.join(meta, "prelude.sh")
        Path(prelude).write_text(_PRELUDE)
        command = ["unshare", "-Urmnpf", "--mount-proc", bash, prelude, scratch, script_dir, str(os.getuid()),
                   str(os.getgid()), *command]
    out_path, err_path = os.path.join(meta, "stdout"), os.path.join(meta, "stderr")
    server = _Server(meta, scratch, seed, nsplug)
    with open(out_path, "wb") as out, open(err_path, "wb") as err:
        process = subprocess.Popen(
            command, cwd=script_dir, env=env, stdin=subprocess.DEVNULL, stdout=out, stderr=err,
            start_new_session=True,
        )
        try:
            trace.status = process.wait(timeout=time_limit)
        except subprocess.TimeoutExpired:
            trace.timed_out = True
            _kill_group(process)
            trace.status = process.returncode
        except BaseException:
            _kill_group(process)
            raise
    # what a best-effort run left in the background (a stand-in still recording) gets up to a
    # second, then the group is ended
    deadline = time.monotonic() + 1.0
    while time.monotonic() < deadline and _group_alive(process.pid):
        time.sleep(0.02)
    _kill_group(process, grace=0.0)
    server.stop()
    trace.stdout = Path(out_path).read_text(errors="replace")
    trace.stderr = Path(err_path).read_text(errors="replace")
    _parse_log(Path(log).read_bytes(), trace, work)
    for call in trace.calls:
        if call.kind in ("nsplug", "pickpos") and call.pid in server.results:
            call.status, call.output = server.results[call.pid]
    trace.outside += server.refused
    after = _snapshot(work)
    trace.written = sorted(
        rel for rel, info in after.items() if rel not in copied or copied[rel][:2] != info[:2]
    )
    for rel in trace.written:
        path = os.path.join(work, rel)
        if os.path.getsize(path) <= 65536 and not _TARG_NAME.match(os.path.basename(rel)):
            try:
                trace.written_lines[rel] = Path(path).read_text(encoding="utf-8").splitlines()
            except (OSError, UnicodeDecodeError):
                pass
    user_after = _snapshot(trace.root)
    changed = sorted(
        {rel for rel in set(before) | set(user_after) if before.get(rel, (0, 0, 0))[:2] != user_after.get(rel, (0, 0, 0))[:2]}
    )
    trace.outside = [os.path.join(trace.root, rel) for rel in changed]
    for line in trace.stderr.splitlines():
        if "Read-only file system" in line and line not in trace.outside:
            trace.outside.append(line.strip())


def _group_alive(pgid: int) -> bool:
    try:
        os.killpg(pgid, 0)
    except (ProcessLookupError, PermissionError):
        return False
    return True


def _kill_group(process: subprocess.Popen[bytes], grace: float = 1.0) -> None:
    """SIGTERM to the script's process group (the namespace's processes die with their init),
    then SIGKILL to what is left."""
    try:
        os.killpg(process.pid, signal.SIGTERM)
    except (ProcessLookupError, PermissionError):
        pass
    deadline = time.monotonic() + grace
    while time.monotonic() < deadline and process.poll() is None:
        time.sleep(0.02)
    try:
        os.killpg(process.pid, signal.SIGKILL)
    except (ProcessLookupError, PermissionError):
        pass
    try:
        process.wait(timeout=5)
    except subprocess.TimeoutExpired:
        pass


def describe(trace: Trace) -> Iterator[str]:
    """Human lines about the run (for the fleet file's header and the command's output)."""
    how = "in its own namespaces (no network, every folder but the scratch copy read-only)" if trace.isolated else (
        "best-effort (no namespaces on this machine: writes outside the copy are detected, not prevented)"
    )
    command = " ".join(shlex.quote(a) for a in [os.path.basename(trace.script), *trace.args])
    yield f"ran `{command}` under bash in a scratch copy of {trace.root}, {how}"
