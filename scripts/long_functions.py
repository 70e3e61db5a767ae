#!/usr/bin/env python3
"""Lists every function in src/ and apps/ longer than N lines (default 150), longest first.

A function is a brace block at namespace or class scope whose header (the text since the previous ';', '{'
or '}' at that scope) looks like a definition: it has a parameter list and is not a class, struct, enum,
union or namespace, nor a variable's initialiser. A lambda assigned to a variable at namespace scope counts
as a function too. Its length runs from the line of its name to the line of its matching closing brace;
lambdas and blocks inside it are part of it. Comments, string and character literals, and preprocessor
lines are blanked before the braces are counted.

usage: scripts/long_functions.py [N] [PATH...]     (paths default to src and apps, relative to the repo)
Prints "file:line  name  length" per function; exits 0.
"""
import os
import re
import sys

EXTENSIONS = (".cpp", ".hpp", ".h", ".cc", ".cxx", ".hxx", ".ipp", ".inl")
CONTAINER = re.compile(r'^\s*(template\s*<.*>\s*)?(class|struct|union|namespace|enum|extern\s+"[^"]*")\b', re.S)
LAMBDA = re.compile(r"=\s*\[[^\]]*\]\s*(\(|\{|mutable\b|->)")


def blank(text):
    """The text with comments, literals and preprocessor lines replaced by spaces; newlines kept."""
    out = []
    i, n = 0, len(text)
    line_start = True
    while i < n:
        c = text[i]
        if line_start and c == "#":
            # a preprocessor line, with its backslash continuations
            while i < n and text[i] != "\n":
                if text[i] == "\\" and i + 1 < n and text[i + 1] == "\n":
                    out.append(" \n")
                    i += 2
                    continue
                out.append(" ")
                i += 1
            continue
        if c == "\n":
            out.append(c)
            line_start = True
            i += 1
            continue
        if c in " \t\r":
            out.append(c)
            i += 1
            continue
        line_start = False
        if text.startswith("//", i):
            while i < n and text[i] != "\n":
                out.append(" ")
                i += 1
        elif text.startswith("/*", i):
            end = text.find("*/", i + 2)
            end = n if end < 0 else end + 2
            out.append(re.sub(r"[^\n]", " ", text[i:end]))
            i = end
        elif c == "R" and text.startswith('R"', i) and (i == 0 or not (text[i - 1].isalnum() or text[i - 1] == "_")):
            open_paren = text.find("(", i + 2)
            delim = ")" + text[i + 2:open_paren] + '"'
            end = text.find(delim, open_paren)
            end = n if end < 0 else end + len(delim)
            out.append('""' + re.sub(r"[^\n]", " ", text[i + 2:end]))
            i = end
        elif c in "\"'":
            if c == "'" and i > 0 and text[i - 1].isalnum():
                # a digit separator (1'000'000)
                out.append(" ")
                i += 1
                continue
            j = i + 1
            while j < n and text[j] != c and text[j] != "\n":
                j += 2 if text[j] == "\\" else 1
            out.append(c + " " * (min(j, n) - i - 1) + (c if j < n else ""))
            i = j + 1
        else:
            out.append(c)
            i += 1
    return "".join(out)


NOT_NAMES = {"__attribute__", "decltype", "alignas", "__declspec", "noexcept", "requires"}
NAME = re.compile(r"((?:[A-Za-z_~]\w*\s*::\s*)*(?:operator\s*(?:\(\s*\)|[^\w\s(]+|\w+)|~?[A-Za-z_]\w*))\s*$")


def function_name(header):
    """The name before the header's first top-level '(' that opens a parameter list, or None."""
    angle = paren = 0
    for k, ch in enumerate(header):
        if paren == 0 and ch == "<":
            angle += 1
        elif paren == 0 and ch == ">" and angle > 0:
            angle -= 1
        elif ch == "(":
            if paren == 0 and angle == 0:
                m = NAME.search(header[:k])
                if m and re.sub(r"\s+", "", m.group(1)) not in NOT_NAMES:
                    return re.sub(r"\s+", "", m.group(1))
            paren += 1
        elif ch == ")":
            paren -= 1
    return None


def functions(path):
    """(line, name, length) of each function defined in the file at path."""
    with open(path, encoding="utf-8", errors="replace") as f:
        text = blank(f.read())
    found = []
    stack = []  # per open brace: ("container" | "function" | "block", start line, name)
    header_start = 0
    i, n = 0, len(text)
    line = 1
    while i < n:
        c = text[i]
        if c == "\n":
            line += 1
        elif c == "{":
            in_body = any(kind != "container" for kind, _, _ in stack)
            if in_body:
                stack.append(("block", 0, None))
            else:
                header = text[header_start:i]
                kind, name, start = classify(header, text, header_start)
                if kind == "init":
                    # a member initialiser of a constructor's list: skip its braces, stay in the header
                    i = matching(text, i)
                    line = text.count("\n", 0, i + 1) + 1
                    i += 1
                    continue
                stack.append((kind, start, name))
            header_start = i + 1
        elif c == "}":
            if stack:
                kind, start, name = stack.pop()
                if kind == "function":
                    found.append((start, name, line - start + 1))
            header_start = i + 1
        elif c == ";" and not any(kind != "container" for kind, _, _ in stack):
            header_start = i + 1
        i += 1
    return found


def matching(text, i):
    """Index of the '}' matching the '{' at i."""
    depth = 0
    for j in range(i, len(text)):
        if text[j] == "{":
            depth += 1
        elif text[j] == "}":
            depth -= 1
            if depth == 0:
                return j
    return len(text) - 1


def classify(header, text, header_start):
    """What a '{' at namespace or class scope opens: (kind, name, line of the name)."""
    stripped = without_template(re.sub(r"^(\s*(public|private|protected)\s*:)+", "", header))
    if CONTAINER.match(stripped) and "(" not in stripped.split("{")[0].split(":")[0]:
        return "container", None, 0
    lam = LAMBDA.search(stripped)
    if lam:
        m = re.search(r"([A-Za-z_]\w*)\s*(\{[^}]*\})?\s*$", stripped[:lam.start()])
        name = m.group(1) if m else "lambda"
        return "function", name, name_line(text, header_start, header, name)
    top = top_level(stripped)
    if "(" not in top:
        return "block", None, 0
    before_paren = top[:top.index("(")]
    if re.search(r"(?<![=!<>])=(?!=)", before_paren) and "operator" not in before_paren:
        return "block", None, 0
    if re.search(r"\)\s*(noexcept\s*)?:(?!:)", top) and re.search(r"[\w>]\s*$", header):
        # in a constructor's member-initialiser list, a '{' right after a name initialises a member
        return "init", None, 0
    name = function_name(stripped) or "?"
    return "function", name, name_line(text, header_start, header, name)


def without_template(header):
    """The header less a leading template parameter list (its default arguments hold '=' and parentheses)."""
    m = re.match(r"\s*template\s*<", header)
    if not m:
        return header
    depth = 1
    for k in range(m.end(), len(header)):
        if header[k] == "<":
            depth += 1
        elif header[k] == ">":
            depth -= 1
            if depth == 0:
                return without_template(header[k + 1:])
    return header


def top_level(header):
    """The header with the insides of its (), [] and {} groups dropped, brackets kept."""
    out, depth = [], 0
    for ch in header:
        if ch in "([{":
            if depth == 0:
                out.append(ch)
            depth += 1
        elif ch in ")]}":
            depth -= 1
            if depth == 0:
                out.append(ch)
        elif depth == 0:
            out.append(ch)
    return "".join(out)


def name_line(text, header_start, header, name):
    """Line number of the function's name in the header (its first line when the name is not found)."""
    short = name.split("::")[-1]
    k = header.find(short + "(") if short else -1
    if k < 0:
        k = header.find(short)
    if k < 0:
        k = len(header) - len(header.lstrip())
    return text.count("\n", 0, header_start + k) + 1


def main(argv):
    limit = 150
    args = argv[1:]
    if args and args[0] in ("-h", "--help"):
        print(__doc__.strip())
        return 0
    if args and args[0].isdigit():
        limit = int(args.pop(0))
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    paths = args or [os.path.join(root, "src"), os.path.join(root, "apps")]
    files = []
    for p in paths:
        if os.path.isfile(p):
            files.append(p)
        for dirpath, _, names in os.walk(p):
            files.extend(os.path.join(dirpath, f) for f in names if f.endswith(EXTENSIONS))
    rows = []
    for path in sorted(files):
        for start, name, length in functions(path):
            if length > limit:
                rows.append((length, os.path.relpath(path, root) if not args else path, start, name))
    rows.sort(key=lambda r: (-r[0], r[1], r[2]))
    for length, path, start, name in rows:
        print(f"{path}:{start}  {name}  {length}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
