"""Text for committed study reports (docs/studies/) without the paths of the machine a study ran
on: a directory option's absolute value (`--bin`, `--out`) becomes a placeholder (BIN, OUT),
and so does that directory inside messages; any other absolute path becomes relative to the
repository when it names a file of the repository, else its last component.

  portable.command(sys.argv)               the command line as a report shows it
  portable.text(message, dirs)             a message, `dirs` = [(absolute dir, placeholder)]
  portable.dirs_of(command)                those pairs read back from a recorded command line
"""
import os
import re

ROOT = os.path.abspath(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".."))
# The study tools' directory options and what stands for an absolute value of each.
PLACEHOLDERS = {"--bin": "BIN", "--out": "OUT"}
# An absolute path: a "/" and a name at the start of the text or after a blank, a quote, "=" or
# "(", up to a blank, a quote or one of | ; : , ( ).
_ABSOLUTE = re.compile(r"(?:^|(?<=[\s`'\"=(]))/[\w.][^\s`'\"|;:,()]*")


def path(p, root=ROOT):
    """An absolute path made portable: inside `root`, relative to it; a file of the repository
    seen in another checkout (its tail names a file under `root`), that tail; else its last
    component. A relative path is returned as it is."""
    if not p.startswith("/"):
        return p
    n = os.path.normpath(p)
    if n == root or n.startswith(root + os.sep):
        return os.path.relpath(n, root)
    parts = [c for c in n.split(os.sep) if c]
    for i in range(1, len(parts)):
        tail = os.path.join(*parts[i:])
        if os.path.exists(os.path.join(root, tail)):
            return tail
    return parts[-1] if parts else "."


def text(s, dirs=()):
    """`s` with each (directory, placeholder) of `dirs` replaced first, longest first, then every
    other absolute path made portable by path()."""
    for d, name in sorted(dirs, key=lambda dn: -len(dn[0])):
        d = os.path.normpath(d) if d else ""
        if d.startswith("/") and d != "/":
            s = re.sub(re.escape(d) + r"(?![^/\s`'\"|;:,()])", name, s)
    return _ABSOLUTE.sub(lambda m: path(m.group(0)), s)


def _words(cmd):
    return cmd.split() if isinstance(cmd, str) else [str(w) for w in cmd]


def dirs_of(cmd):
    """(absolute directory, placeholder) for each absolute --bin / --out value of a command line
    (a list of words or one string; `--out DIR` and `--out=DIR` both)."""
    words, pairs = _words(cmd), []
    for i, w in enumerate(words):
        opt, _, val = w.partition("=")
        if opt in PLACEHOLDERS and val:
            pairs.append((val, PLACEHOLDERS[opt]))
        elif i > 0 and words[i - 1] in PLACEHOLDERS:
            pairs.append((w, PLACEHOLDERS[words[i - 1]]))
    return [(d, name) for d, name in pairs if d.startswith("/")]


def command(cmd):
    """A command line (a list of words or one string) as a report shows it."""
    return text(" ".join(_words(cmd)), dirs_of(cmd))
