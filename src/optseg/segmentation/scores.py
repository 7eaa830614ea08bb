"""Word-segmentation scores as that community defines them (bootphon/wordseg's ``wordseg-eval``).

* token: a predicted word is correct iff a gold word has the same start and end;
* type: the lexicon of distinct predicted words against the gold lexicon (over the whole corpus);
* boundary_all: boundary positions including each utterance's two edges (always right);
* boundary_noedge: boundaries between units only.

Precision = correct / predicted, recall = correct / gold, F = 2·correct / (predicted + gold); a score with
nothing to count is 0.  Intervals: percentile bootstrap over utterances (or sessions), which keeps the
dependence between the boundaries of one utterance.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import sparse

from .metrics import PRF

SCORES = ("token", "type", "boundary_all", "boundary_noedge")


@dataclass(frozen=True)
class ScoreCounts:
    """Per-utterance counts from which every score (and every bootstrap resample) is made.

    ``per_utterance[name]`` is a ``(3, n_utterances)`` array of (correct, predicted, gold) for the token
    and boundary scores; ``predicted_types``/``gold_types`` are utterance × word-type incidence matrices."""

    per_utterance: dict
    predicted_types: sparse.csr_matrix
    gold_types: sparse.csr_matrix

    @property
    def n_utterances(self) -> int:
        return self.predicted_types.shape[0]

    def totals(self) -> dict[str, PRF]:
        out = {name: _prf(*counts.sum(axis=1)) for name, counts in self.per_utterance.items()}
        pred, gold = _present(self.predicted_types), _present(self.gold_types)
        out["type"] = _prf(int((pred & gold).sum()), int(pred.sum()), int(gold.sum()))
        return {name: out[name] for name in SCORES}


def _prf(correct, predicted, gold) -> PRF:
    correct, predicted, gold = int(correct), int(predicted), int(gold)
    return PRF(correct, predicted - correct, gold - correct)


def _present(incidence) -> np.ndarray:
    return np.asarray(incidence.sum(axis=0)).ravel() > 0


def count(sequences, predicted, gold) -> ScoreCounts:
    """Counts for utterances ``sequences`` (lists of units) segmented by the boundary flags ``predicted``
    and ``gold`` (one flag between each pair of neighbouring units)."""
    sequences = [list(seq) for seq in sequences]
    lengths = np.array([len(seq) for seq in sequences], dtype=np.int64)
    if (lengths == 0).any():
        raise ValueError(f"utterance {int(np.argmin(lengths)) + 1} is empty")
    pred_edges, utt = _edges(predicted, lengths, "predicted")
    gold_edges, _ = _edges(gold, lengths, "gold")
    n = len(lengths)
    per = {}
    starts, ends = _words(pred_edges, utt)
    gold_inside = np.cumsum(gold_edges)
    hit = gold_edges[starts] & gold_edges[ends] & (gold_inside[ends - 1] - gold_inside[starts] == 0)
    gold_starts, gold_ends = _words(gold_edges, utt)
    per["token"] = np.stack([np.bincount(utt[starts], weights=hit, minlength=n),
                             np.bincount(utt[starts], minlength=n), np.bincount(utt[gold_starts], minlength=n)])
    both = pred_edges & gold_edges
    per["boundary_all"] = np.stack([np.bincount(utt, weights=w, minlength=n) for w in (both, pred_edges, gold_edges)])
    inner = np.ones(len(utt), dtype=bool)
    inner[np.concatenate([[0], np.cumsum(lengths + 1)[:-1]])] = False       # each utterance's first edge
    inner[np.cumsum(lengths + 1) - 1] = False                                 # and its last
    per["boundary_noedge"] = np.stack([np.bincount(utt, weights=w & inner, minlength=n)
                                       for w in (both, pred_edges, gold_edges)])
    per = {name: counts.astype(np.int64) for name, counts in per.items()}
    units = _flat_units(sequences)
    lexicon: dict = {}
    pred_ids = _word_ids(units, starts, ends, lexicon)
    gold_ids = _word_ids(units, gold_starts, gold_ends, lexicon)
    shape = (n, max(len(lexicon), 1))
    return ScoreCounts(per, _incidence(utt[starts], pred_ids, shape), _incidence(utt[gold_starts], gold_ids, shape))


def _edges(flags, lengths, what) -> tuple[np.ndarray, np.ndarray]:
    """Edge flags at positions ``0 … n`` of every utterance, concatenated, and the utterance of each."""
    flags = list(flags)
    if len(flags) != len(lengths):
        raise ValueError(f"{what} has {len(flags)} utterances, the corpus {len(lengths)}")
    edges = np.ones(int((lengths + 1).sum()), dtype=bool)
    base = np.concatenate([[0], np.cumsum(lengths + 1)[:-1]])
    for k, (row, n) in enumerate(zip(flags, lengths)):
        row = np.asarray(row, dtype=bool)
        if len(row) != n - 1:
            raise ValueError(f"{what} utterance {k + 1} has {len(row)} boundary flags for {n} units")
        edges[base[k] + 1: base[k] + n] = row
    return edges, np.repeat(np.arange(len(lengths)), lengths + 1)


def _words(edges: np.ndarray, utt: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(start, end) edge positions of every word: consecutive edges of one utterance."""
    at = np.flatnonzero(edges)
    same = utt[at[:-1]] == utt[at[1:]]
    return at[:-1][same], at[1:][same]


def _flat_units(sequences) -> list:
    """Units aligned with the edge positions: position ``p`` of the edge array starts unit ``units[p]``."""
    units = []
    for seq in sequences:
        units.extend(seq)
        units.append(None)
    return units


def _word_ids(units, starts, ends, lexicon) -> np.ndarray:
    """A type id per word (its units as a tuple), growing the shared ``lexicon``."""
    return np.array([lexicon.setdefault(tuple(units[a:b]), len(lexicon))
                     for a, b in zip(starts.tolist(), ends.tolist())], dtype=np.int64)


def _incidence(rows, ids, shape) -> sparse.csr_matrix:
    return sparse.csr_matrix((np.ones(len(ids), dtype=np.int64), (rows, ids)), shape=shape)


def score(sequences, predicted, gold) -> dict[str, PRF]:
    """The four scores of one segmentation."""
    return count(sequences, predicted, gold).totals()


def bootstrap(counts: ScoreCounts, resamples: int = 1000, seed: int = 0, level: float = 0.95) -> dict:
    """Percentile bootstrap intervals over utterances: ``{score: {precision|recall|fscore: [lo, hi]}}``."""
    n = counts.n_utterances
    rng = np.random.default_rng(seed)
    draws = {name: [] for name in SCORES}
    for chunk in np.array_split(np.arange(resamples), max(1, resamples // 100)):
        picks = rng.integers(0, n, size=(len(chunk), n))
        weights = np.bincount((picks + n * np.arange(len(chunk))[:, None]).ravel(),
                              minlength=len(chunk) * n).reshape(len(chunk), n)
        for name, per in counts.per_utterance.items():
            draws[name].append(weights @ per.T)                                   # (chunk, 3)
        pred = (counts.predicted_types.T @ weights.T).T > 0
        gold = (counts.gold_types.T @ weights.T).T > 0
        draws["type"].append(np.stack([(pred & gold).sum(axis=1), pred.sum(axis=1), gold.sum(axis=1)], axis=1))
    tail = 100 * (1 - level) / 2
    out = {}
    for name in SCORES:
        correct, predicted, gold = np.concatenate(draws[name]).T.astype(float)
        values = {"precision": _ratio(correct, predicted), "recall": _ratio(correct, gold),
                  "fscore": _ratio(2 * correct, predicted + gold)}
        out[name] = {key: [float(v) for v in np.percentile(vals, [tail, 100 - tail])] for key, vals in values.items()}
    return out


def _ratio(num: np.ndarray, den: np.ndarray) -> np.ndarray:
    return np.divide(num, den, out=np.zeros_like(num), where=den > 0)
