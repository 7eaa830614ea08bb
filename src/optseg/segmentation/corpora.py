"""Corpus readers and writers: utterances (or sessions) as units with gold boundaries.

Formats:

* ``tagged`` — bootphon/wordseg's phonologised text: phones separated by spaces, ``;esyll`` after each
  syllable, ``;eword`` after each word.  Units are phones, or syllables (``unit="syllable"``).
* ``words`` — words separated by spaces; units are the characters of a word, or its pieces between
  ``unit_sep`` (e.g. ``/`` between syllables).
* ``log`` — a demonstration log (:mod:`optseg.logs`); units are actions, sessions are sequences and the
  ``segment`` column gives the gold high-level segments.
* ``50salads`` — the 50 Salads activity annotations (a folder of ``*activityAnnotation*.txt`` or one file):
  at ``level="mid"`` units are mid-level actions (``_prep/_core/_post`` phases merged) and gold boundaries
  fall where the high-level activity changes; at ``level="phase"`` units are the phases and gold boundaries
  fall between action instances.

Every bad line is refused with an :class:`~optseg.errors.InputError` naming the file and the line.  A
blank line is refused too (it has no units), except blank lines at the end of a file.
"""
from __future__ import annotations

import re
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from ..errors import InputError
from ..fileio import write_text

FORMATS = ("tagged", "words", "log", "50salads")
SYLLABLE, WORD = ";esyll", ";eword"
PHASES = ("prep", "core", "post")
_PHASE = re.compile(r"^(?P<action>.+)_(?P<phase>prep|core|post)$")


class LineError(InputError):
    """Bad input located by the line of a text corpus (``row`` holds the 1-based line number)."""

    def __init__(self, message: str, path, line: int):
        super().__init__(message, path, line)
        self.args = (f"{path}, line {line}: {message}",)


@dataclass(frozen=True)
class Corpus:
    """``sequences[k]`` are the units of utterance ``k``, ``gold[k]`` its boundary flags (one between each
    pair of neighbouring units; ``None`` where the source has no gold), ``rows[k]`` where it starts in the
    source (line or data row) and ``names[k]`` what it is called there; ``extra[k]`` is what a writer
    needs to write it back (per format)."""

    format: str
    path: str
    sequences: list
    gold: list | None
    rows: list
    names: list
    extra: list

    def __len__(self) -> int:
        return len(self.sequences)

    def words(self, flags=None) -> list[list[list]]:
        """Each utterance cut into words (gold words unless ``flags`` are given)."""
        flags = self.gold if flags is None else flags
        out = []
        for seq, row in zip(self.sequences, flags):
            cuts = np.concatenate([[0], np.flatnonzero(row) + 1, [len(seq)]])
            out.append([seq[a:b] for a, b in zip(cuts[:-1], cuts[1:])])
        return out

    def head(self, n: int) -> Corpus:
        """The first ``n`` utterances."""
        return replace(self, sequences=self.sequences[:n], gold=None if self.gold is None else self.gold[:n],
                       rows=self.rows[:n], names=self.names[:n], extra=self.extra[:n])


def read_corpus(path, format: str, unit: str = "phone", unit_sep: str | None = None, level: str = "mid") -> Corpus:
    """Read ``path`` in one of :data:`FORMATS`."""
    if format not in FORMATS:
        raise InputError(f"unknown format {format!r} (expected one of {', '.join(FORMATS)})", path)
    if not Path(path).exists():
        raise InputError("no such file or folder", path)
    if format == "tagged":
        return read_tagged(path, unit)
    if format == "words":
        return read_words(path, unit_sep)
    if format == "log":
        return read_log_corpus(path)
    return read_50salads(path, level)


def _lines(path) -> list[tuple[int, str]]:
    """(line number, text) of every line up to the last non-blank one; a blank line before it is refused."""
    try:
        text = Path(path).read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as err:
        raise InputError(f"cannot read the file: {err}", path) from None
    lines = text.splitlines()
    while lines and not lines[-1].strip():
        lines.pop()
    if not lines:
        raise InputError("the file has no utterances", path)
    for number, line in enumerate(lines, start=1):
        if not line.strip():
            raise LineError("a blank line has no units", path, number)
    return list(enumerate(lines, start=1))


def _flags(word_lengths) -> np.ndarray:
    """Boundary flags of a sequence made of words of these lengths."""
    flags = np.zeros(sum(word_lengths) - 1, dtype=bool)
    flags[np.cumsum(word_lengths)[:-1] - 1] = True
    return flags


def _corpus(format, path, parsed, extra) -> Corpus:
    """A corpus from (line, words) pairs, each word a list of units."""
    sequences = [[unit for word in words for unit in word] for _, words in parsed]
    gold = [_flags([len(word) for word in words]) for _, words in parsed]
    rows = [number for number, _ in parsed]
    return Corpus(format, str(path), sequences, gold, rows, [f"line {n}" for n in rows], extra)


# --- tagged -------------------------------------------------------------------------------------------

def read_tagged(path, unit: str = "phone") -> Corpus:
    """Phones (or syllables) as units, ``;eword`` as gold.  ``extra[k]`` flags, per phone-level unit, the
    units that end a syllable (so that a writer keeps the syllables)."""
    if unit not in ("phone", "syllable"):
        raise InputError(f"unknown unit {unit!r} (expected phone or syllable)", path)
    parsed, extra = [], []
    for number, line in _lines(path):
        words = _tagged_words(line.split(), path, number)
        if unit == "phone":
            parsed.append((number, [[phone for phone, _ in word] for word in words]))
            extra.append([ends for word in words for _, ends in word])
        else:
            parsed.append((number, [_syllables(word, path, number) for word in words]))
            extra.append(None)
    return _corpus("tagged", path, parsed, extra)


def _tagged_words(tokens, path, number) -> list[list[tuple[str, bool]]]:
    """Words as lists of (phone, ends a syllable)."""
    if not [t for t in tokens if t not in (SYLLABLE, WORD)]:
        raise LineError("no units on this line", path, number)
    if tokens[-1] != WORD:
        raise LineError(f"the line does not end with {WORD}", path, number)
    if tokens[0] == SYLLABLE:
        raise LineError(f"the line begins with {SYLLABLE}", path, number)
    words, word = [], []
    for token in tokens:
        if token == WORD:
            if not word:
                raise LineError(f"an empty word ({WORD} with no phone before it)", path, number)
            words.append(word)
            word = []
        elif token == SYLLABLE:
            if not word or word[-1][1]:
                raise LineError(f"an empty syllable ({SYLLABLE} with no phone before it)", path, number)
            word[-1] = (word[-1][0], True)
        else:
            word.append((token, False))
    if SYLLABLE in tokens and not all(word[-1][1] for word in words):
        raise LineError(f"a word does not end with {SYLLABLE}", path, number)
    return words


def _syllables(word, path, number) -> list[str]:
    """A word's syllables, each its phones joined by spaces."""
    if not word[-1][1]:
        raise LineError(f"syllable units need {SYLLABLE} tags: a word does not end with {SYLLABLE}", path, number)
    syllables, current = [], []
    for phone, ends in word:
        current.append(phone)
        if ends:
            syllables.append(" ".join(current))
            current = []
    return syllables


def _write_tagged(corpus: Corpus, words_per_utt) -> str:
    lines = []
    for words, ends in zip(words_per_utt, corpus.extra):
        tokens, k = [], 0
        for word in words:
            for i, unit in enumerate(word):
                last = i == len(word) - 1
                if ends is None:                       # syllable units
                    tokens += unit.split() + [SYLLABLE]
                else:
                    tokens.append(unit)
                    if ends[k] or (last and any(ends)):
                        tokens.append(SYLLABLE)
                k += 1
            tokens.append(WORD)
        lines.append(" ".join(tokens))
    return "\n".join(lines) + "\n"


# --- words --------------------------------------------------------------------------------------------

def read_words(path, unit_sep: str | None = None) -> Corpus:
    """Words separated by whitespace; units are characters, or the pieces between ``unit_sep``."""
    if unit_sep is not None and (not unit_sep or unit_sep.isspace()):
        raise InputError("the unit separator must be a non-blank string", path)
    parsed = []
    for number, line in _lines(path):
        words = [list(word) if unit_sep is None else word.split(unit_sep) for word in line.split()]
        if any("" in word for word in words):
            raise LineError(f"an empty unit (two {unit_sep!r} in a row, or one at a word's edge)", path, number)
        parsed.append((number, words))
    return _corpus("words", path, parsed, [unit_sep] * len(parsed))


def _write_words(corpus: Corpus, words_per_utt) -> str:
    sep = corpus.extra[0] if corpus.extra else None
    return "".join(" ".join((sep or "").join(word) for word in words) + "\n" for words in words_per_utt)


# --- demonstration logs -------------------------------------------------------------------------------

def read_log_corpus(path) -> Corpus:
    """Sessions as sequences of action names; gold from the ``segment`` column where every row has one."""
    from ..logs import read_log

    return log_corpus(read_log(path), path)


def log_corpus(log, path="<log>") -> Corpus:
    """A :class:`~optseg.logs.DemoLog` already in memory as a corpus."""
    names = log.domain.action_names
    cuts = log.offsets
    sequences = [[names[a] for a in log.action[a0:a1]] for a0, a1 in zip(cuts[:-1], cuts[1:])]
    gold = None
    if log.has_segments:
        gold = [log.segment[a0 + 1:a1] != log.segment[a0:a1 - 1] for a0, a1 in zip(cuts[:-1], cuts[1:])]
    return Corpus("log", str(path), sequences, gold, [int(a0) + 1 for a0 in cuts[:-1]], log.session_ids,
                  [log] * len(sequences))


def _write_log(corpus: Corpus, flags, path) -> None:
    from ..logs import write_log

    log = corpus.extra[0]
    segment = np.concatenate([np.array([f"{name}:{k}" for k in np.concatenate([[0], np.cumsum(row)])], dtype=object)
                              for name, row in zip(corpus.names, flags)])
    write_log(replace(log, segment=segment), path)


# --- 50 Salads ----------------------------------------------------------------------------------------

@dataclass(frozen=True)
class _Interval:
    start: int
    end: int
    label: str
    row: int


def read_50salads(path, level: str = "mid") -> Corpus:
    """One sequence per annotation file (files in name order)."""
    if level not in ("mid", "phase"):
        raise InputError(f"unknown level {level!r} (expected mid or phase)", path)
    path = Path(path)
    files = sorted(path.glob("*activityAnnotation*.txt")) if path.is_dir() else [path]
    if not files:
        raise InputError("no *activityAnnotation*.txt files in this folder", path)
    sequences, gold, rows, names, extra = [], [], [], [], []
    for file in files:
        phases, activities = _read_intervals(file)
        instances = _instances(phases)
        if level == "mid":
            sequences.append([_PHASE.match(group[0].label)["action"] for group in instances])
            owners = [_owner(group, activities, file) for group in instances] if activities else None
            gold.append(None if owners is None else np.array(owners[1:]) != np.array(owners[:-1]))
        else:
            sequences.append([p.label for group in instances for p in group])
            gold.append(_flags([len(group) for group in instances]))
        rows.append(instances[0][0].row)
        names.append(file.name)
        extra.append((file, instances, level))
    has_gold = all(g is not None for g in gold)
    return Corpus("50salads", str(path), sequences, gold if has_gold else None, rows, names, extra)


def _read_intervals(file) -> tuple[list[_Interval], list[_Interval]]:
    """Phase intervals in time order (start, end, label) and the high-level activity intervals."""
    phases, activities = [], []
    for number, line in _lines(file):
        fields = line.split()
        if len(fields) != 3:
            raise LineError("expected '<start> <end> <label>'", file, number)
        try:
            start, end = int(fields[0]), int(fields[1])
        except ValueError:
            raise LineError("the timestamps must be integers", file, number) from None
        if end < start:
            raise LineError("the interval ends before it starts", file, number)
        interval = _Interval(start, end, fields[2], number)
        (phases if _PHASE.match(fields[2]) else activities).append(interval)
    if not phases:
        raise InputError("no action phases (labels ending in _prep, _core or _post)", file)
    phases.sort(key=lambda p: (p.start, p.end, p.label))
    return phases, activities


def _instances(phases) -> list[list[_Interval]]:
    """Action instances in time order: a phase continues the latest instance of its action when its phase
    advances (prep → core → post) and no other instance has started since that one did; otherwise it
    starts a new instance.  Instances that start together (annotators gave several actions the very same
    intervals) thus stay whole instead of interleaving."""
    groups: list[list[_Interval]] = []
    ranks: list[int] = []
    latest: dict[str, int] = {}
    for p in phases:
        m = _PHASE.match(p.label)
        action, rank = m["action"], PHASES.index(m["phase"])
        k = latest.get(action)
        if k is None or rank <= ranks[k] or any(g[0].start > groups[k][0].start for g in groups[k + 1:]):
            groups.append([])
            ranks.append(rank)
            k = latest[action] = len(groups) - 1
        groups[k].append(p)
        ranks[k] = rank
    return groups


def _owner(group, activities, file) -> int:
    """The high-level interval an action instance starts in (the latest-starting one, if they overlap);
    failing that, the one it overlaps most (a few instances start a moment before their activity)."""
    start, end = group[0].start, max(p.end for p in group)
    holding = [k for k, a in enumerate(activities) if a.start <= start <= a.end]
    if holding:
        return max(holding, key=lambda k: (activities[k].start, k))
    overlap = [min(end, a.end) - max(start, a.start) for a in activities]
    best = int(np.argmax(overlap))
    if overlap[best] <= 0:
        raise LineError("the action lies in no high-level activity interval", file, group[0].row)
    return best


def _write_50salads(corpus: Corpus, flags, out) -> None:
    """One annotation file per sequence in the folder ``out``: the phase intervals as read, plus one
    ``segment_<k>`` interval per predicted segment (which a reader takes for a high-level activity)."""
    out = Path(out)
    for (file, instances, level), row in zip(corpus.extra, flags):
        units = instances if level == "mid" else [[p] for group in instances for p in group]
        cuts = np.concatenate([[0], np.flatnonzero(row) + 1, [len(units)]])
        lines = [f"{p.start} {p.end} {p.label}" for group in instances for p in group]
        for k, (a, b) in enumerate(zip(cuts[:-1], cuts[1:])):
            members = [p for group in units[a:b] for p in group]
            lines.append(f"{members[0].start} {max(p.end for p in members)} segment_{k}")
        write_text(out / Path(file).name, "\n".join(lines) + "\n")


# --- writing ------------------------------------------------------------------------------------------

def write_corpus(corpus: Corpus, flags, out) -> None:
    """Write the corpus segmented by ``flags``, in the format it was read from (a folder for 50 Salads)."""
    flags = [np.asarray(row, dtype=bool) for row in flags]
    if corpus.format == "log":
        _write_log(corpus, flags, out)
    elif corpus.format == "50salads":
        _write_50salads(corpus, flags, out)
    else:
        writer = _write_tagged if corpus.format == "tagged" else _write_words
        write_text(out, writer(corpus, corpus.words(flags)))
