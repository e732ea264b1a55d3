"""ctest's `runpath` test: no program or module of the build loads libraries from the working
directory.

An empty RUNPATH or RPATH entry (CMake pads a short one with ':') or a relative one is resolved
against the working directory, so a library planted in the folder a user runs cubist in (a
downloaded model's) would be loaded and run. Each FILE's entries are checked; each program after
--run is also started with `--version` in a folder where every library it needs is planted as a
file that is not a library, which the loader would refuse to start with.
Usage: check_runpath.py FILE... [--run PROGRAM...]
"""
import os
import subprocess
import sys
import tempfile


def dynamic_section(path):
    return subprocess.run(["readelf", "-d", path], check=True, capture_output=True, text=True).stdout


def bracketed(line):
    return line.split("[", 1)[1].rsplit("]", 1)[0]


def relative_entries(path):
    problems = []
    for line in dynamic_section(path).splitlines():
        for tag in ("(RUNPATH)", "(RPATH)"):
            if tag in line:
                value = bracketed(line)
                relative = [e for e in value.split(":") if not e.startswith(("/", "$ORIGIN"))]
                if relative:
                    problems.append(f"{path}: {tag.strip('()')} '{value}' has {len(relative)} entries "
                                    f"relative to the working directory ({relative[0]!r} first)")
    return problems


def loads_from_working_directory(program):
    needed = [bracketed(l) for l in dynamic_section(program).splitlines() if "(NEEDED)" in l]
    with tempfile.TemporaryDirectory() as folder:
        for name in needed:
            with open(os.path.join(folder, name), "w") as planted:
                planted.write("not a library\n")
        run = subprocess.run([os.path.abspath(program), "--version"], cwd=folder, capture_output=True, text=True)
    if run.returncode != 0:
        return [f"{program}: started among planted copies of {', '.join(needed)}, it failed "
                f"({run.returncode}): {run.stderr.strip()}"]
    return []


def main(args):
    files, programs = args, []
    if "--run" in args:
        at = args.index("--run")
        files, programs = args[:at], args[at + 1:]
    problems = []
    for path in files + programs:
        problems += relative_entries(path)
    for program in programs:
        problems += loads_from_working_directory(program)
    for line in problems:
        print(line)
    print(f"checked {len(files + programs)} files, started {len(programs)} programs: "
          f"{len(problems)} problems")
    return 1 if problems else 0


if __name__ == "__main__":
    if len(sys.argv) < 2:
        sys.exit("usage: check_runpath.py FILE... [--run PROGRAM...]")
    sys.exit(main(sys.argv[1:]))
