#!/usr/bin/python3
"""Lists the longest function bodies of C++ files and checks a limit.

    scripts/function-sizes.py [--limit N] [--top K] PATH...

PATH is a file or a folder (its *.cpp, *.h and *.inc files, recursively). A function's size
is the number of lines from the line of its opening brace to the line of its closing brace,
both included; lambdas and local classes count toward the function around them. Prints the
K longest (default 10) and, with --limit, every function longer than N lines; the exit status
is 1 when there is one, else 0.

The scanner is lexical, which is enough for this code base: comments, string and character
literals and preprocessor lines are blanked, then a brace whose preceding text ends like a
function head (a parameter list, optionally followed by qualifiers, attributes, a trailing
return type or a constructor's initializers) opens a function when it sits directly in a
namespace, a class body or the file.
"""
import argparse
import os
import re
import sys

HEAD_END = re.compile(
    r"\)\s*(?:const|noexcept(?:\s*\([^()]*\))?|override|final|mutable|&&|&|\s|->[^{;]*|__attribute__\s*\(\(.*?\)\))*$",
    re.S)
CONTROL = re.compile(r"\b(if|for|while|switch|catch|return|sizeof|alignas|decltype)\s*\($")
SCOPE = re.compile(r"\b(namespace|class|struct|union|enum)\b[^;(){}]*$")


def blank(text):
    """Comments, literals and preprocessor lines replaced by spaces (newlines kept)."""
    out = []
    i, n = 0, len(text)
    line_start = True
    while i < n:
        c = text[i]
        if line_start and c in " \t":
            out.append(c)
            i += 1
            continue
        if line_start and c == "#":
            while i < n and text[i] != "\n":
                if text[i] == "\\" and i + 1 < n and text[i + 1] == "\n":
                    out.append(" \n")
                    i += 2
                    continue
                out.append(" ")
                i += 1
            continue
        line_start = False
        if text.startswith("//", i):
            while i < n and text[i] != "\n":
                out.append(" ")
                i += 1
            continue
        if text.startswith("/*", i):
            end = text.find("*/", i + 2)
            end = n if end < 0 else end + 2
            out.append(re.sub(r"[^\n]", " ", text[i:end]))
            i = end
            continue
        m = re.match(r'R"([^()\s]*)\(', text[i:i + 20])
        if m:
            end = text.find(")" + m.group(1) + '"', i)
            end = n if end < 0 else end + len(m.group(1)) + 2
            out.append(re.sub(r"[^\n]", " ", text[i:end]))
            i = end
            continue
        if c in "\"'":
            j = i + 1
            while j < n and text[j] != c:
                j += 2 if text[j] == "\\" else 1
            out.append(c + " " * (j - i - 1) + c)
            i = j + 1
            continue
        if c == "\n":
            line_start = True
        out.append(c)
        i += 1
    return "".join(out)


def function_name(head):
    """The identifier before the parameter list: the parenthesized group before the qualifiers."""
    m = re.search(r"\)\s*:\s*[\w:<>, ]+[({]", head)  # a constructor's initializer list
    end = m.start() if m else head.rstrip().rfind(")")
    while end >= 0:
        depth, i = 0, end
        while i >= 0:
            depth += {")": 1, "(": -1}.get(head[i], 0)
            if depth == 0:
                break
            i -= 1
        name = re.search(r"([~\w:]+(?:<[^<>]*>)?)\s*$", head[:i])
        if name and name.group(1) not in ("__attribute__", "noexcept", "alignas"):
            return name.group(1)
        end = head.rfind(")", 0, i)
    return "?"


def functions(path):
    text = blank(open(path, encoding="utf-8", errors="replace").read())
    stack = []  # per open brace: "scope", "function" or "block"
    starts = []
    found = []
    last = 0  # where the text before the next brace starts
    for i, c in enumerate(text):
        if c == ";" and not any(k == "function" for k, *_ in stack):
            last = i + 1
        if c == "{":
            head = text[last:i]
            in_function = any(k == "function" for k, *_ in stack)
            if in_function:
                stack.append(("block",))
            elif SCOPE.search(head.split(")")[-1]) and not HEAD_END.search(head.rstrip()):
                stack.append(("scope",))
            elif HEAD_END.search(head.rstrip()) or re.search(r"\)\s*:\s*[\w:<>, ]+[({]", head):
                name = function_name(head)
                if CONTROL.search(head.rstrip()[: head.rstrip().rfind("(") + 1]):
                    stack.append(("block",))
                else:
                    stack.append(("function", name, text.count("\n", 0, i) + 1))
            else:
                stack.append(("block",))
            last = i + 1
        elif c == "}":
            if stack:
                entry = stack.pop()
                if entry[0] == "function":
                    end = text.count("\n", 0, i) + 1
                    found.append((end - entry[2] + 1, entry[1], path, entry[2]))
            if not any(k == "function" for k, *_ in stack):
                last = i + 1
    return found


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("paths", nargs="+")
    parser.add_argument("--limit", type=int)
    parser.add_argument("--top", type=int, default=10)
    options = parser.parse_args()
    files = []
    for p in options.paths:
        if os.path.isdir(p):
            for root, _, names in os.walk(p):
                files += [os.path.join(root, n) for n in sorted(names) if n.endswith((".cpp", ".h", ".inc"))]
        else:
            files.append(p)
    found = sorted((f for path in files for f in functions(path)), reverse=True)
    for size, name, path, line in found[: options.top]:
        print(f"{size:5d}  {name}  {path}:{line}")
    if options.limit is not None:
        over = [f for f in found if f[0] > options.limit]
        for size, name, path, line in over:
            print(f"over {options.limit} lines: {name} ({size} lines) at {path}:{line}", file=sys.stderr)
        return 1 if over else 0
    return 0


if __name__ == "__main__":
    sys.exit(main())
