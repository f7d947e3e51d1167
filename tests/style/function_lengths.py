#!/usr/bin/env python3
"""Lists C++ function definitions longer than a limit (signature to closing brace, in lines).

usage: function_lengths.py [--max N] FILE...   exit 1 if any function is longer than N.
Comments, string and character literals are blanked first; a function is a brace block opened
at namespace, class or file scope whose head (the text since the previous ';', '{' or '}')
holds a parenthesis and is not a class, namespace, enum or initialiser.
"""
import re
import sys


def blank(src):
    out, i, n = [], 0, len(src)
    while i < n:
        c = src[i]
        if src.startswith('//', i):
            j = src.find('\n', i)
            j = n if j < 0 else j
            out.append(' ' * (j - i)); i = j
        elif src.startswith('/*', i):
            j = src.find('*/', i + 2)
            j = n if j < 0 else j + 2
            out.append(re.sub(r'[^\n]', ' ', src[i:j])); i = j
        elif c == 'R' and src.startswith('R"', i):
            m = re.match(r'R"([^(]*)\(', src[i:])
            end = src.find(')' + m.group(1) + '"', i) if m else -1
            j = n if end < 0 else end + len(m.group(1)) + 2
            out.append(re.sub(r'[^\n]', ' ', src[i:j])); i = j
        elif c in '"\'':
            if c == "'" and i > 0 and (src[i - 1].isalnum()):  # digit separator 1'000
                out.append(' '); i += 1; continue
            j = i + 1
            while j < n and src[j] != c:
                j += 2 if src[j] == '\\' else 1
            j = min(j + 1, n)
            out.append(c + re.sub(r'[^\n]', ' ', src[i + 1:j - 1]) + c); i = j
        else:
            out.append(c); i += 1
    return ''.join(out)


def functions(path):
    text = blank(open(path, encoding='utf-8').read())
    text = re.sub(r'^\s*#.*$', lambda m: ' ' * len(m.group(0)), text, flags=re.M)
    stack, head_start, found = [], 0, []  # stack of (kind, start offset, head)
    for i, c in enumerate(text):
        if c in ';':
            head_start = i + 1
        elif c == '{':
            head = text[head_start:i]
            outer = [k for k, _, _ in stack]
            in_code = 'function' in outer or 'block' in outer
            words = head.split()
            if in_code:
                kind = 'block'
            elif re.search(r'\b(namespace|extern)\b', head) and '(' not in head:
                kind = 'scope'
            elif re.search(r'\b(class|struct|union|enum)\b', head) and not re.search(r'\)\s*(const|noexcept|override|final|\s)*(->[^{]*)?$', head.strip()):
                kind = 'scope'
            elif '(' in head and not re.search(r'=\s*$', head.strip()) and re.search(r'\)[^()]*$', head):
                kind = 'function'
            else:
                kind = 'block'
            stack.append((kind, head_start, head))
            head_start = i + 1
        elif c == '}':
            if stack:
                kind, start, head = stack.pop()
                if kind == 'function':
                    s = start + len(head) - len(head.lstrip())
                    first = text.count('\n', 0, s) + 1
                    last = text.count('\n', 0, i) + 1
                    name = re.sub(r'\s+', ' ', head.strip())
                    name = name[:name.find('(')].split()[-1] if '(' in name else name
                    found.append((last - first + 1, first, name))
            head_start = i + 1
    return found


def main(argv):
    limit, files = 150, []
    it = iter(argv)
    for a in it:
        if a == '--max':
            limit = int(next(it))
        else:
            files.append(a)
    bad = 0
    rows = []
    for f in files:
        for length, line, name in functions(f):
            rows.append((length, f, line, name))
    rows.sort(reverse=True)
    for length, f, line, name in rows:
        if length > limit:
            print(f'{f}:{line}: {name} is {length} lines (at most {limit})')
            bad += 1
    print(f'{len(rows)} functions in {len(files)} files, the longest {rows[0][0] if rows else 0} lines; {bad} over {limit}')
    return 1 if bad else 0


if __name__ == '__main__':
    sys.exit(main(sys.argv[1:]))
