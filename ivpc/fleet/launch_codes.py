"""Diagnostic codes of `ivpc targ --from-launch` (and of `ivpc check`/`ivpc run` on a launch script).

F030-F039 were first given to the launch-script reader that read bash without running it; since
the script is traced under bash, F031-F035 and F038 no longer occur. Their entries stay, marked
retired, so that a code never gets a second meaning.
"""

from __future__ import annotations

from ivpc.diagnostics import Code, Severity


def _retired(code: str, severity: Severity, title: str, what: str) -> Code:
    return Code(
        code,
        severity,
        f"(retired) {title}",
        doc=f"""\
## What it detects
Nothing any more. It was reported by ivpc's own reader of launch scripts for {what}. Launch
scripts are now run under bash with recording stand-ins (docs/targ.md), so every value is the one
bash computes and this situation cannot arise.

## Why it matters
The code is kept so that it never gets another meaning; a suppression naming it is harmless.

## Example
(none: no longer reported)

## Fix
Nothing to do.
""",
        removed="launch scripts are traced under bash now, so ivpc's own reader that reported it is gone.",
    )


SCRIPT_NOT_RUN = Code(
    "F030",
    Severity.ERROR,
    "launch script cannot be read or run",
    doc="""\
## What it detects
`ivpc targ --from-launch` (or `ivpc check`/`ivpc run` on a `.sh` file) was given a script that
does not exist or cannot be read, a folder too large to copy for the trace, or a machine without
bash.

## Why it matters
Nothing is traced, so there is nothing to translate or check.

## Example
`ivpc targ --from-launch lanuch.sh`

## Fix
Give the right script; for a script in a very large folder, name the mission folder with `--root`.
""",
)

VALUE_NOT_EVALUATED = _retired("F031", Severity.WARNING, "launch script value cannot be evaluated",
                               "a value it did not evaluate (`$(ls tmp | wc -l)`)")
CONSTRUCT_NOT_TRANSLATED = _retired("F032", Severity.WARNING, "launch script construct not translated",
                                    "a construct it did not evaluate (subshells, `=~`)")
CONDITION_NOT_DECIDED = _retired("F033", Severity.WARNING, "launch script condition cannot be decided",
                                 "a condition it could not decide (`read`, `$(hostname)`)")
COMMAND_NOT_TRANSLATED = _retired("F034", Severity.INFO, "launch script command not translated",
                                  "a command that was neither nsplug nor a known launch command")
ENVIRONMENT_VALUE = _retired("F035", Severity.INFO, "launch script reads a variable it never sets",
                             "a variable the script reads without setting it")

NSPLUG_CALL_NOT_TRANSLATED = Code(
    "F036",
    Severity.WARNING,
    "nsplug command not translated",
    doc="""\
## What it detects
An nsplug command the script ran that writes no targ file: it only prints (`-h`, `-v`, `-m`),
writes to the terminal (`-t`), or lacks its input or output file.

## Why it matters
There is no targ file to put in the fleet file.

## Example
```sh
nsplug meta_vehicle.moos -t VNAME=abe
```

## Fix
Nothing, when the command was meant to print; otherwise give it an output file.
""",
)

NO_NSPLUG_CALLS = Code(
    "F037",
    Severity.ERROR,
    "launch script runs no nsplug command",
    doc="""\
## What it detects
A launch script that, traced under bash with the given arguments, ran no nsplug command.

## Why it matters
There is nothing to translate: the fleet file would be empty.

## Example
A `launch.sh` that stops at `exit 1` because a file it needs is not in its folder, or whose
nsplug lines are all inside `if [ "$1" = build ]`.

## Fix
Read the script's own messages (shown with this error); pass the arguments that select the nsplug
branch after `--` (`ivpc targ --from-launch launch.sh -- build`), or translate the script that runs
nsplug (a `launch_vehicle.sh`).
""",
)

MACRO_VALUE_UNKNOWN = _retired("F038", Severity.WARNING, "macro written empty: its value could not be evaluated",
                               "a macro whose value it did not evaluate")

OUTPUT_WRITTEN_TWICE = Code(
    "F039",
    Severity.WARNING,
    "launch script writes the same targ file twice",
    doc="""\
## What it detects
Two nsplug commands of the script with the same output file.

## Why it matters
The second overwrites the first, which is almost always a copy-paste slip (`targ_henry.bhv` for
both vehicles). The fleet keeps the last one, as the script's result does.

## Example
```sh
nsplug meta_vehicle.bhv targ_henry.bhv -f VNAME=henry
nsplug meta_vehicle.bhv targ_henry.bhv -f VNAME=gilda
```

## Fix
Give each run its own output.
""",
)

SCRIPT_TIMED_OUT = Code(
    "F040",
    Severity.ERROR,
    "launch script stopped at the time limit",
    doc="""\
## What it detects
A launch script still running when the trace's time limit (`--time-limit`, default 60 s) ran out:
a loop that never ends, a command that waits for something that never comes. The script and
everything it started were killed.

## Why it matters
What it would have done after that point is unknown; the translation holds only the nsplug runs
made before.

## Example
```sh
while [ ! -f ready.txt ]; do sleep 1; done
```

## Fix
Pass the arguments that make the script only build its files (`-- --just_make`), or raise the
limit with `--time-limit`.
""",
)

WRITE_OUTSIDE = Code(
    "F041",
    Severity.ERROR,
    "launch script wrote (or tried to write) outside its folder",
    doc="""\
## What it detects
The traced script changed, created or deleted a file outside the scratch copy of its mission
folder (`rm -rf ../logs`, a write to an absolute path, nsplug writing to `/tmp/x.moos`). Where
the machine allows namespaces the write was blocked ("Read-only file system"); otherwise it was
detected by comparing the user's folder before and after.

## Why it matters
A translation must not touch anything; a script that writes outside its folder also does so when
it is really launched.

## Example
```sh
rm -f /home/me/missions/shared/obstacles.txt
```

## Fix
Check what the script writes there; keep generated files inside the mission folder.
""",
)

SCRIPT_ASKED_FOR_INPUT = Code(
    "F042",
    Severity.WARNING,
    "launch script asked for input",
    doc="""\
## What it detects
The script read from its standard input (`read ANSWER` after "Hit any key to continue"). A trace
gives it none: the `read` got end of input and the script went on (or stopped) as it does then.

## Why it matters
What the script does after the prompt may not be what it does when someone answers it.

## Example
```sh
echo -n "Hit any key to continue launch"
read ANSWER
```

## Fix
Trace the script without the option that makes it ask (often `--verbose`).
""",
)

WOULD_LAUNCH = Code(
    "F043",
    Severity.INFO,
    "launch script would start MOOS-IvP programs",
    doc="""\
## What it detects
A MOOS-IvP program the script started (or queried) during the trace: `pAntler targ_abe.moos`,
`uMAC`, `uPokeDB`, `ktm`. In a trace these are inert stand-ins that print nothing: nothing was
launched.

## Why it matters
It shows what a real launch would start: with no "only make the files" option (`--just_make`),
this is the script's launch.

## Example
```sh
pAntler targ_shoreside.moos >& /dev/null &
```

## Fix
Nothing to fix; `ivpc run launch.sh` runs the communities it would launch.
""",
)

SCRIPT_FAILED = Code(
    "F044",
    Severity.WARNING,
    "launch script exited with an error",
    doc="""\
## What it detects
The traced script ended with a non-zero exit status (its last message is shown), other than by
signalling its own process group as MOOS-IvP launch scripts do at the end (`kill -- -$$`).

## Why it matters
It may have stopped before some of its nsplug commands.

## Example
```sh
unzip -q benchmark_obstacles.zip     # the file is not in the folder: bash -e stops here
```

## Fix
Read the message; add the missing file or pass the arguments the script needs after `--`.
""",
)

COMMAND_NOT_FOUND = Code(
    "F045",
    Severity.WARNING,
    "launch script ran a command the trace does not have",
    doc="""\
## What it detects
A command the script ran that is not a system program, not one of the trace's MOOS-IvP
stand-ins, and not a script in the mission folder (`get_heron_info.sh` from a lab's own
repository). It failed with "command not found", as in bash.

## Why it matters
The values the script takes from it are missing.

## Example
```sh
VNAME=`get_heron_info.sh --name`
```

## Fix
Put the helper script in the mission folder for the trace, or pass the arguments that avoid it
(`--sim`).
""",
)

NSPATCH_NOT_REPRODUCED = Code(
    "F046",
    Severity.WARNING,
    "nspatch is not reproduced by ivpc",
    doc="""\
## What it detects
The script ran `nspatch` (patch a stem `.moos`/`.bhv` file into a target). The trace recorded
the call, but ivpc does not implement nspatch, so its target file was not made.

## Why it matters
That targ file is missing from the translation.

## Example
```sh
nspatch --stem=stem.moos patch.xmoos --targ=targ_abe.moos
```

## Fix
Write the patched file by hand into the mission, or add it to the fleet file as a template.
""",
)
