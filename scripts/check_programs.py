#!/usr/bin/env python3
"""Fails when the project calls a program that setup does not install.

Scans what runs on a user's machine or in CI -- the test scripts and CMake tests, the
Makefile, .ci/run and the scripts under scripts/ -- for the external programs they call
(commands in command position, `command -v X` probes, CMake COMMAND and find_program
names, subprocess calls in Python), finds each program's Debian package (`dpkg -S` of
`command -v`), and accepts it only when that package is listed in scripts/packages.txt,
pulled in by a listed package (Depends / Pre-Depends, recursively), or part of every Debian
system (Essential or Priority: required). Anything else is named with the file, the line and
the package to add, and the exit status is 1. A program that is not installed at all is an
error too: the tests would fail on it.

Usage: scripts/check_programs.py [REPO]   (REPO: the source tree, default: this script's ..)
"""
import pathlib
import re
import shlex
import shutil
import subprocess
import sys

SHELL_WORDS = {
    # keywords
    "if", "then", "else", "elif", "fi", "for", "while", "until", "do", "done", "case", "esac",
    "in", "function", "select", "time", "!", "[[", "]]", "{", "}", "(", ")", ";;",
    # builtins
    "echo", "printf", "read", "cd", "exit", "return", "set", "unset", "export", "local",
    "declare", "trap", "shift", "source", ".", "eval", "exec", "test", "[", "true", "false",
    "command", "type", "wait", "kill", "pwd", "let", "break", "continue", "shopt", "getopts",
    "mapfile", "readarray", "alias", "hash", "ulimit", "umask", "jobs", "fg", "bg", "disown",
    ":", "builtin", "caller", "enable", "help", "logout", "popd", "pushd", "dirs", "typeset",
    "readonly", "times", "compgen", "complete",
}
# Programs that run another program: (options that take an argument, positional args to skip).
WRAPPERS = {
    "sudo": ({"-u", "-g"}, 0),
    "env": ({"-u", "-C", "-S"}, 0),
    "timeout": ({"-s", "-k", "--signal", "--kill-after"}, 1),
    "nice": ({"-n"}, 0),
    "xvfb-run": ({"-s", "-n", "-f", "-e", "-p", "--server-args", "--server-num"}, 0),
    "stdbuf": ({"-i", "-o", "-e"}, 0),
}
SEPARATORS = {"|", "||", "&&", ";", "&", "|&", "then", "do", "else", "elif", "!", "{", "(", "time"}


def strip_comment(line: str) -> str:
    """Drops a # comment that is not inside quotes or part of a word ($#, ${#x})."""
    quote = None
    for i, c in enumerate(line):
        if quote:
            if c == quote:
                quote = None
        elif c in "'\"":
            quote = c
        elif c == "#" and (i == 0 or line[i - 1] in " \t;|&("):
            return line[:i]
    return line


def shell_logical_lines(text: str):
    """(line number, text) of each logical line, comments and here-documents removed."""
    lines = text.split("\n")
    i = 0
    while i < len(lines):
        start = i
        line = strip_comment(lines[i])
        while line.endswith("\\") and i + 1 < len(lines):
            i += 1
            line = line[:-1] + " " + strip_comment(lines[i])
        i += 1
        heredoc = re.search(r"<<-?\s*['\"]?(\w+)['\"]?", line)
        if heredoc:
            tag = heredoc.group(1)
            while i < len(lines) and lines[i].strip() != tag:
                i += 1
            i += 1
        yield start + 1, line


def command_substitutions(line: str):
    """The text of each $( ... ) and ` ... ` in a line (they hold commands of their own)."""
    out = []
    depth, start = 0, None
    j = 0
    while j < len(line):
        if line.startswith("$(", j) and not line.startswith("$((", j):
            if depth == 0:
                start = j + 2
            depth += 1
            j += 2
            continue
        if line[j] == ")" and depth > 0:
            depth -= 1
            if depth == 0:
                out.append(line[start:j])
        j += 1
    out += re.findall(r"`([^`]*)`", line)
    return out


def tokens(line: str):
    try:
        lexer = shlex.shlex(line, posix=True, punctuation_chars=";&|()")
        lexer.whitespace_split = True
        lexer.commenters = ""
        return list(lexer)
    except ValueError:
        return line.split()


def shell_commands(line: str):
    """Program names a shell line runs: words in command position, and `command -v` probes."""
    found = []
    line = re.sub(r"'[^']*'", "''", line)  # single-quoted text is data, $( ) in it too
    for sub in command_substitutions(line):
        found += shell_commands(sub)
    # Quoted text is data, except the command substitutions taken above.
    line = re.sub(r"\$\(\((?:[^()]|\([^()]*\))*\)\)", "$__", line)  # $(( arithmetic ))
    words = tokens(re.sub(r"\$\([^()]*\)", " $__ ", line))
    at_start = True
    k = 0
    while k < len(words):
        w = words[k]
        # case WORD in PATTERN) ... ;; PATTERN) ...: patterns are not commands.
        if w == "case":
            while k < len(words) and words[k] != "in":
                k += 1
            w = ";;"
        if w == ";;":
            while k < len(words) and words[k] != ")":
                k += 1
            at_start = True
            k += 1
            continue
        if w in SEPARATORS or w in ("((", "))"):
            at_start = True
            k += 1
            continue
        if at_start:
            if re.fullmatch(r"[A-Za-z_][A-Za-z_0-9]*(\[[^]]*\])?\+?=.*", w):  # assignment
                k += 1
                if w.endswith("=") and k < len(words) and words[k] == "(":  # an array: name=( ... )
                    while k < len(words) and words[k] != ")":
                        k += 1
                    k += 1
                continue
            if w == "command" and k + 1 < len(words) and words[k + 1] in ("-v", "-V"):
                if k + 2 < len(words):
                    found.append(words[k + 2])
                at_start = False
                k += 3
                continue
            if w in WRAPPERS:
                found.append(w)
                takes_arg, positional = WRAPPERS[w]
                k += 1
                while k < len(words) and (words[k].startswith("-") or "=" in words[k]):
                    k += 2 if words[k] in takes_arg else 1
                k += positional
                continue
            if w not in SHELL_WORDS:
                found.append(w)
            at_start = w in ("!", "time", "exec", "{", "(")
        k += 1
    return found


def is_program_name(word: str) -> bool:
    """A literal external name (not a variable, a project path or an option)."""
    return bool(re.fullmatch(r"(/[\w.+-]+)*[A-Za-z_][\w.+-]*", word)) and word not in SHELL_WORDS


def make_to_shell(line: str) -> str:
    """A Makefile recipe line as the shell sees it: make's own $(VAR) references become a
    placeholder (their values are the Makefile's, not programs), $$ becomes $."""
    previous = None
    while previous != line:
        previous = line
        line = re.sub(r"(?<!\$)\$[({][^(){}]*[)}]", "$__", line)
    return line.replace("$$", "$")


def scan_shell(path: pathlib.Path, text: str, recipe_only=False):
    functions = set(re.findall(r"^\s*(?:function\s+)?([\w-]+)\s*\(\)", text, re.M))
    for number, line in shell_logical_lines(text):
        if recipe_only:
            if not line.startswith("\t"):
                continue
            line = make_to_shell(line.lstrip("\t").lstrip("@-+"))
        for program in shell_commands(line):
            if is_program_name(program) and program not in functions:
                yield number, program


def cmake_targets(repo: pathlib.Path):
    names = set()
    for f in repo.rglob("CMakeLists.txt"):
        if "build" in f.relative_to(repo).parts[0]:
            continue
        names |= set(re.findall(r"add_(?:executable|library|custom_target)\(\s*([\w.+-]+)", f.read_text()))
    return names


def scan_cmake(path: pathlib.Path, text: str, targets):
    text = re.sub(r"#[^\n]*", "", text)
    for m in re.finditer(r"\bCOMMAND\s+(\S+)(?:\s+-E\s+env((?:\s+\S+=\S*)*)\s+(\S+))?", text):
        program = (m.group(3) or m.group(1)).strip('"')
        if program.startswith("$") or program in targets:  # a variable, a generator expression, ours
            continue
        yield text.count("\n", 0, m.start()) + 1, program
    for m in re.finditer(r"find_program\(\s*\w+\s+(?:NAMES\s+)?([^)]*)\)", text):
        for word in m.group(1).split():
            if word.isupper():  # PATHS, HINTS, REQUIRED, ... end the name list
                break
            yield text.count("\n", 0, m.start()) + 1, word.strip('"')


def scan_python(path: pathlib.Path, text: str):
    calls = r"subprocess\.(?:run|call|check_call|check_output|Popen)\(\s*\[\s*['\"]([\w.+/-]+)['\"]"
    for pattern in (calls, r"shutil\.which\(\s*['\"]([\w.+-]+)['\"]"):
        for m in re.finditer(pattern, text):
            yield text.count("\n", 0, m.start()) + 1, m.group(1)


def listed_packages(repo: pathlib.Path):
    packages = []
    for line in (repo / "scripts" / "packages.txt").read_text().splitlines():
        line = line.split("#", 1)[0].strip()
        if line.startswith("fuzz:"):
            line = line[len("fuzz:"):].strip()
        packages += line.split()
    return packages


def installed_packages():
    """name -> (essential, priority, [alternatives per dependency]); plus provides -> names."""
    fmt = "${Package}\t${db:Status-Abbrev}\t${Essential}\t${Priority}\t${Pre-Depends}, ${Depends}\t${Provides}\n"
    out = subprocess.run(["dpkg-query", "-W", "-f", fmt], capture_output=True, text=True, check=True).stdout
    db, provides = {}, {}
    for row in out.splitlines():
        name, status, essential, priority, depends, provided = (row.split("\t") + [""] * 6)[:6]
        if not status.startswith("ii"):
            continue
        deps = []
        for dep in depends.split(","):
            alts = [re.sub(r"[\s(:].*", "", a.strip()) for a in dep.split("|")]
            alts = [a for a in alts if a]
            if alts:
                deps.append(alts)
        db[name] = (essential == "yes", priority, deps)
        for p in provided.split(","):
            p = re.sub(r"[\s(:].*", "", p.strip())
            if p:
                provides.setdefault(p, []).append(name)
    return db, provides


def closure(roots, db, provides):
    seen, todo = set(), list(roots)
    while todo:
        name = todo.pop()
        for real in [name] if name in db else provides.get(name, []):
            if real in seen:
                continue
            seen.add(real)
            for alts in db[real][2]:
                todo += [a for a in alts if a in db or a in provides][:1]
    return seen


# Where Debian's packages put programs. Not /usr/local or a user's own PATH: a program found
# only there was installed by hand, which is exactly what a fresh machine lacks.
SYSTEM_PATH = "/usr/sbin:/usr/bin:/sbin:/bin"


def packages_of(programs):
    """program -> (path, Debian package): (None, None) when not installed, (path, "") when
    no package owns it. One dpkg -S for all (it is slow to start)."""
    paths, candidates = {}, {}
    for program in programs:
        path = shutil.which(program, path=SYSTEM_PATH) if "/" not in program else \
            (program if pathlib.Path(program).is_file() else None)
        paths[program] = path
        if path:
            c = {path, str(pathlib.Path(path).resolve())}
            c |= {x[len("/usr"):] if x.startswith("/usr/") else "/usr" + x for x in set(c)}
            candidates[program] = c
    owner = {}
    every = sorted(set().union(*candidates.values())) if candidates else []
    if every:
        out = subprocess.run(["dpkg", "-S"] + every, capture_output=True, text=True).stdout
        for row in out.splitlines():
            packages, _, file = row.partition(": ")
            owner[file.strip()] = packages.split(",")[0].split(":")[0].strip()
    result = {}
    for program, path in paths.items():
        if not path:
            result[program] = (None, None)
        else:
            found = [owner[c] for c in sorted(candidates[program]) if c in owner]
            result[program] = (path, found[0] if found else "")
    return result


def main():
    repo = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else pathlib.Path(__file__).resolve().parent.parent)
    targets = cmake_targets(repo)
    calls = []  # (file, line, program)
    files = sorted(repo.glob("tests/**/*.sh")) + sorted(repo.glob("scripts/**/*.sh"))
    files += [repo / ".ci" / "run"]
    for f in files:
        calls += [(f, n, p) for n, p in scan_shell(f, f.read_text())]
    calls += [(repo / "Makefile", n, p) for n, p in scan_shell(repo / "Makefile", (repo / "Makefile").read_text(), True)]
    cmake_files = [repo / "CMakeLists.txt"] + sorted(repo.glob("cmake/*.cmake"))
    cmake_files += sorted(repo.glob("tests/**/CMakeLists.txt")) + sorted(repo.glob("src/**/CMakeLists.txt"))
    for f in cmake_files:
        calls += [(f, n, p) for n, p in scan_cmake(f, f.read_text(), targets)]
    for f in sorted(repo.glob("scripts/**/*.py")) + sorted(repo.glob("tests/**/*.py")) + sorted(repo.glob("src/**/*.py")):
        calls += [(f, n, p) for n, p in scan_python(f, f.read_text())]

    db, provides = installed_packages()
    listed = listed_packages(repo)
    allowed = closure(listed, db, provides)
    problems = []
    checked = packages_of({program for _, _, program in calls})
    for f, line, program in calls:
        path, package = checked[program]
        where = f"{f.relative_to(repo)}:{line}"
        if path is None:
            problems.append(f"{where}: calls `{program}`, which is not installed here: add its Debian "
                            f"package to scripts/packages.txt (apt-file search {program}), or do without it")
        elif not package:
            problems.append(f"{where}: calls `{program}` ({path}), which no Debian package owns: "
                            f"tests may only call programs that setup installs")
        elif package not in allowed and not db.get(package, (False, "", []))[0] \
                and db.get(package, (False, "", []))[1] != "required":
            problems.append(f"{where}: calls `{program}` from the Debian package `{package}`, which "
                            f"scripts/packages.txt does not list (nor does a listed package depend on it): "
                            f"add `{package}` there, or do without the program")
    for p in problems:
        print("check_programs: " + p, file=sys.stderr)
    print(f"check_programs: {len(calls)} calls of {len(checked)} programs in {len(files) + len(cmake_files) + 1} "
          f"files; {len(problems)} from packages setup does not install")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
