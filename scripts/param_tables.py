#!/usr/bin/env python3
"""Keeps the parameter tables of the READMEs equal to what `dirtflow describe --markdown` prints.

A table sits between `<!-- params:PLUGIN begin -->` and `<!-- params:PLUGIN end -->`; the
plugins' parameter declarations are the one source, the READMEs carry copies made from them.

  scripts/param_tables.py check  --dirtflow build/bin/dirtflow [--every-plugin] [README ...]
  scripts/param_tables.py update --dirtflow build/bin/dirtflow [README ...]

Without README arguments: stages/*/README.md and plugins/*/README.md. `check` prints, for each
table that differs, the file, the plugin and a diff, and exits 1; with --every-plugin it also
fails for a plugin whose table no README carries. `update` rewrites the tables in place.
"""
import argparse
import difflib
import glob
import os
import re
import subprocess
import sys

MARKER = re.compile(r"^<!-- params:([a-z0-9_]+) (begin|end) -->$")


def generated(dirtflow, plugin=None):
    """The block (markers included) `dirtflow describe --markdown` prints for a plugin."""
    command = [dirtflow, "describe", "--markdown"] + ([plugin] if plugin else [])
    result = subprocess.run(command, capture_output=True, text=True)
    if result.returncode != 0:
        raise RuntimeError(" ".join(command) + " failed: " + result.stderr.strip())
    return result.stdout


def blocks(path, lines):
    """(plugin, first line, last line) of every marked table; raises on a broken pair."""
    found, open_at = [], None
    for number, line in enumerate(lines):
        m = MARKER.match(line.rstrip("\n"))
        if not m:
            continue
        plugin, kind = m.groups()
        if kind == "begin":
            if open_at is not None:
                raise RuntimeError(f"{path}:{number + 1}: table of '{plugin}' begins inside "
                                   f"the table of '{open_at[0]}'")
            open_at = (plugin, number)
        else:
            if open_at is None or open_at[0] != plugin:
                raise RuntimeError(f"{path}:{number + 1}: end of '{plugin}' without its begin")
            found.append((plugin, open_at[1], number))
            open_at = None
    if open_at is not None:
        raise RuntimeError(f"{path}:{open_at[1] + 1}: table of '{open_at[0]}' has no end marker")
    return found


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("mode", choices=["check", "update"])
    parser.add_argument("--dirtflow", required=True, help="the dirtflow executable")
    parser.add_argument("--every-plugin", action="store_true",
                        help="check: fail for a plugin whose table no README carries")
    parser.add_argument("readmes", nargs="*")
    args = parser.parse_intermixed_args()
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    readmes = args.readmes or sorted(glob.glob(os.path.join(root, "stages/*/README.md")) +
                                     glob.glob(os.path.join(root, "plugins/*/README.md")))
    problems, carried = 0, set()
    try:
        for path in readmes:
            with open(path, encoding="utf-8") as f:
                lines = f.readlines()
            result = list(lines)
            for plugin, begin, end in reversed(blocks(path, lines)):
                carried.add(plugin)
                want = generated(args.dirtflow, plugin).splitlines(keepends=True)
                have = lines[begin:end + 1]
                if have == want:
                    continue
                result[begin:end + 1] = want
                if args.mode == "check":
                    problems += 1
                    print(f"{path}:{begin + 1}: the parameter table of '{plugin}' differs from "
                          f"`dirtflow describe --markdown {plugin}` "
                          f"(scripts/param_tables.py update rewrites it):")
                    sys.stdout.writelines(difflib.unified_diff(
                        have, want, fromfile=f"{path} ({plugin})", tofile="generated"))
            if args.mode == "update" and result != lines:
                with open(path, "w", encoding="utf-8") as f:
                    f.writelines(result)
                print(f"updated {path}")
        if args.mode == "check" and args.every_plugin:
            every = re.findall(r"^<!-- params:([a-z0-9_]+) begin -->$", generated(args.dirtflow),
                               re.M)
            for plugin in every:
                if plugin not in carried:
                    problems += 1
                    print(f"no README carries the parameter table of '{plugin}' (add the "
                          f"markers <!-- params:{plugin} begin --> and end to its README, then "
                          f"run scripts/param_tables.py update)")
    except (OSError, RuntimeError) as e:
        print(f"param_tables: {e}", file=sys.stderr)
        return 2
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
