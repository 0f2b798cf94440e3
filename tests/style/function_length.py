#!/usr/bin/env python3
"""The style rule "no hand-written function over about 150 lines" (ARCHITECTURE.md, Conventions), as a check.

Finds the outermost function bodies of C++ files by brace matching over the text with comments, strings and
preprocessor lines blanked, and lists every one longer than --max lines (default 150). Generated code
(a `generated/` folder) is not hand-written and is skipped. Exit 0 when none is longer, 1 otherwise (the list on
stdout), 2 on bad usage. `--self-test` proves that the check catches a long function and passes a short one.

  python3 tests/style/function_length.py [--max N] DIR_OR_FILE ...
  python3 tests/style/function_length.py --self-test
"""
import re, sys, os

KEYWORDS = {"if", "for", "while", "switch", "catch", "return", "sizeof", "decltype", "alignof", "static_assert", "noexcept", "requires"}

def strip(src):
    out = []; i = 0; n = len(src)
    while i < n:
        c = src[i]
        if src.startswith("//", i):
            j = src.find("\n", i);  j = n if j < 0 else j
            out.append(" " * (j - i)); i = j
        elif src.startswith("/*", i):
            j = src.find("*/", i + 2); j = n if j < 0 else j + 2
            out.append(re.sub(r"[^\n]", " ", src[i:j])); i = j
        elif src.startswith('R"', i) and (i == 0 or not (src[i-1].isalnum() or src[i-1] == '_')):
            m = re.match(r'R"([^(]*)\(', src[i:])
            end = src.find(")" + m.group(1) + '"', i)
            j = end + len(m.group(1)) + 2
            out.append(re.sub(r"[^\n]", " ", src[i:j])); i = j
        elif c == '"' or (c == "'" and not (i > 0 and src[i-1].isalnum())):
            j = i + 1
            while j < n and src[j] != c:
                j += 2 if src[j] == "\\" else 1
            j += 1
            out.append(c + " " * (j - i - 2) + c); i = j
        elif c == "#" and (i == 0 or src[i-1] == "\n"):
            j = i
            while True:
                k = src.find("\n", j); k = n if k < 0 else k
                if k > 0 and src[k-1] == "\\": j = k + 1; continue
                break
            out.append(re.sub(r"[^\n]", " ", src[i:k])); i = k
        else:
            out.append(c); i += 1
    return "".join(out)

def func_name(header):
    h = header.strip()
    # drop trailing qualifiers / trailing return / ctor init list
    # find the last ')' that closes a parameter list: walk from end skipping qualifiers
    h2 = re.sub(r"\s+", " ", h)
    # strip ctor initializer list: ") : a(b), c{d}" -> keep up to matching ')'
    depth = 0; close = -1
    # locate the '(' of the function parameter list: first top-level '(' after the name
    m = None
    for mm in re.finditer(r"([~A-Za-z_][\w:<>,~ ]*?|operator\s*\S+?)\s*\(", h2):
        pass
    # simpler: find first '(' at depth 0 (of <>) not preceded by keyword
    i = 0; angle = 0
    while i < len(h2):
        ch = h2[i]
        if ch == "(":
            name = re.search(r"([~\w:]+|operator\s*[^\s(]+|\])\s*$", h2[:i])
            return (name.group(1) if name else ""), h2
        i += 1
    return None, h2

def analyze(path):
    return analyze_text(open(path, encoding="utf-8", errors="replace").read())


def analyze_text(src):
    s = strip(src)
    res = []
    stack = []  # entries: (kind, start_line, name)
    last = 0  # index after last ; { }
    line = 1
    in_func = 0
    i = 0
    paren = 0
    for i, ch in enumerate(s):
        if ch == "\n": line += 1
        elif ch == "(": paren += 1
        elif ch == ")": paren -= 1
        elif ch == "{":
            header = s[last:i]
            kind = "block"
            name = None
            if in_func == 0:
                hs = header.strip()
                hs1 = re.sub(r"\s+", " ", hs)
                if re.search(r"\)\s*(const|noexcept(\s*\([^)]*\))?|override|final|mutable|&|&&|\s)*(->\s*[\w:<>,\s*&]+)?\s*$", hs1) or \
                   re.search(r"\)\s*(const|noexcept|override|final)*\s*:\s*.*$", hs1) and not re.match(r"^(case|default|public|private|protected)\b", hs1):
                    nm, _ = func_name(hs1)
                    if nm is not None and nm.split("::")[-1] not in KEYWORDS and not re.match(r"^(namespace|struct|class|enum|union|extern)\b", hs1):
                        kind = "func"; name = nm
                        if name == "]" : name = "<lambda>"
                        # TEST macros
                        mt = re.match(r"^(TEST|TEST_F|TEST_P|TYPED_TEST)\s*\(([^)]*)\)", hs1)
                        if mt: name = mt.group(1) + "(" + mt.group(2).replace(" ", "") + ")"
            stack.append((kind, line, name))
            if kind == "func": in_func += 1
            elif in_func: in_func += 1
            last = i + 1
        elif ch == "}":
            if stack:
                kind, start, name = stack.pop()
                if in_func: in_func -= 1
                if kind == "func":
                    res.append((line - start + 1, start, line, name))
            last = i + 1
        elif ch == ";" and paren == 0:
            last = i + 1
    return res


def sources(paths):
    for p in paths:
        if os.path.isfile(p):
            yield p
            continue
        for root, dirs, files in os.walk(p):
            dirs[:] = sorted(d for d in dirs if d not in ('generated', 'node_modules', 'build') and not d.startswith('.'))
            for f in sorted(files):
                if f.endswith(('.cpp', '.hpp', '.cc', '.h')):
                    yield os.path.join(root, f)


def self_test():
    def function(name, body_lines):
        return 'int %s(int x) {\n' % name + '  x += 1;  // { a brace in a comment\n' * body_lines + '  return x;\n}\n'
    text = function('Short', 147) + 'namespace n {\n' + function('Long', 149) + '}  // namespace n\n'
    found = {name: n for n, _, _, name in analyze_text(text)}
    ok = found.get('Short') == 150 and found.get('Long') == 152
    print('self-test %s: %s' % ('passed' if ok else 'FAILED', found))
    return 0 if ok else 1


if __name__ == "__main__":
    args = sys.argv[1:]
    if args == ['--self-test']:
        sys.exit(self_test())
    limit = 150
    if len(args) >= 2 and args[0] == '--max':
        limit = int(args[1])
        args = args[2:]
    if not args:
        print(__doc__, file=sys.stderr)
        sys.exit(2)
    rows = []
    for f in sources(args):
        for n, a, b, nm in analyze(f):
            if n > limit:
                rows.append((n, f, a, b, nm))
    for n, f, a, b, nm in sorted(rows, reverse=True):
        print(f"{n:5d} {f}:{a}-{b} {nm}")
    if rows:
        print('%d function(s) over %d lines: split them (ARCHITECTURE.md, Conventions)' % (len(rows), limit))
    sys.exit(1 if rows else 0)
