"""The mdl rule: two-part code lengths by hand, and the choice it makes on Saffran-style streams."""
import json
import math

import numpy as np
import pytest

from optseg.cli import main
from optseg.segmentation.segmenter import Segmenter
from optseg.segmentation.selection import (candidates, choose, code_length, corpus_length, lexicon_length,
                                           shortest, words)


def saffran(lexicon, utterances=40, per_utterance=6, seed=0):
    """Utterances of words drawn at random, never the same word twice in a row, and their gold flags."""
    rng = np.random.default_rng(seed)
    sequences, gold, previous = [], [], -1
    for _ in range(utterances):
        chosen = []
        for _ in range(per_utterance):
            previous = int(rng.choice([k for k in range(len(lexicon)) if k != previous]))
            chosen.append(lexicon[previous])
        sequences.append([unit for word in chosen for unit in word])
        flags = np.zeros(len(sequences[-1]) - 1, dtype=bool)
        flags[np.cumsum([len(word) for word in chosen])[:-1] - 1] = True
        gold.append(flags)
    return sequences, gold


def same(a, b):
    return all(np.array_equal(x, y) for x, y in zip(a, b, strict=True))


def test_code_length_of_a_tiny_segmentation_by_hand():
    # "ab | ab | c": types ab, c spelled "a b # c #" (a, b, c once, # twice, 5 symbols);
    # tokens ab twice and c once of 3
    tokens = words([list("ababc")], [[False, True, False, True]])
    assert tokens == [("a", "b"), ("a", "b"), ("c",)]
    lexicon = 3 * math.log2(5) + 2 * math.log2(5 / 2)
    corpus = 2 * math.log2(3 / 2) + math.log2(3)
    assert lexicon_length(tokens) == pytest.approx(lexicon)
    assert corpus_length(tokens) == pytest.approx(corpus)
    assert code_length(tokens) == pytest.approx(12.3645, abs=1e-4)
    # one word of one type: the corpus costs nothing, the lexicon spells "a b a b c #"
    whole = words([list("ababc")], [[False] * 4])
    assert corpus_length(whole) == 0
    assert code_length(whole) == pytest.approx(2 * math.log2(6) + 4 * math.log2(3))


def test_a_symbol_that_looks_like_the_end_mark_costs_like_any_other():
    # a unit named "#" must not merge with the end-of-word mark
    assert lexicon_length([("#",)]) == pytest.approx(2.0)


def test_the_true_words_of_a_saffran_stream_have_the_shortest_code():
    lexicon = [["tu", "pi", "ro"], ["go", "la", "bu"], ["bi", "da", "ku"], ["pa", "do", "ti"]]
    sequences, gold = saffran(lexicon)
    shifted = [np.roll(flags, 1) for flags in gold]          # every cut one syllable late
    syllables = [np.ones_like(flags) for flags in gold]
    whole = [np.zeros_like(flags) for flags in gold]
    assert choose(sequences, [shifted, syllables, gold, whole]) == 2
    assert choose(sequences, [gold, gold]) == 0               # a tie goes to the first


def test_mdl_keeps_the_candidate_that_cuts_the_true_words():
    # "ka mi" begins two words, "ru de" two others: forward TP halves inside those words, so the paper's
    # rule on ftp cuts there; other candidates do not, and their segmentation is the shorter code
    lexicon = [["ka", "mi", "so"], ["ka", "mi", "lu"], ["bo", "ne", "ti"], ["ru", "de", "fa"], ["ru", "de", "go"]]
    sequences, gold = saffran(lexicon)
    paper_ftp = Segmenter("paper", "ftp").fit(sequences)
    assert not same(paper_ftp.boundaries(sequences), gold)
    mdl = Segmenter("mdl").fit(sequences)
    assert (mdl.selected.rule, mdl.selected.measure) == ("paper", "btp")     # first of the shortest
    assert same(mdl.boundaries(sequences), gold)
    assert mdl.threshold() == mdl.selected.threshold()
    assert same(mdl.values(sequences), mdl.selected.values(sequences))
    fitted = [c.fit(sequences) for c in candidates(mdl)]
    lengths = [code_length(words(sequences, f.boundaries(sequences))) for f in fitted]
    assert min(lengths) == pytest.approx(code_length(words(sequences, gold)))
    assert lengths[0] > min(lengths)


def test_mdl_lets_one_unit_words_through_where_the_relative_rule_cannot():
    lexicon = [["pa"], ["bi", "ku"], ["go", "la", "tu"], ["da", "ro", "pi"]]
    sequences, gold = saffran(lexicon)
    assert not same(Segmenter("relative").fit(sequences).boundaries(sequences), gold)
    assert same(Segmenter("mdl").fit(sequences).boundaries(sequences), gold)


def test_candidates_are_every_other_rule_once_with_the_template_settings():
    template = Segmenter("mdl", edge_marker=True, min_count=2)
    pairs = [(c.rule, c.measure) for c in candidates(template)]
    assert pairs == [(r, m) for r in ("paper", "absolute", "relative") for m in ("ftp", "btp", "mi")] + \
        [("bidirectional", "ftp")]
    assert all(c.edge_marker and c.min_count == 2 for c in candidates(template))
    chosen = shortest(template, [list("abcabd")])
    assert chosen.model is not None and chosen.rule != "mdl"


def test_mdl_fits_on_training_and_segments_other_sequences():
    train, _ = saffran([["ka", "mi", "so"], ["bo", "ne", "ti"], ["ru", "de", "fa"]])
    mdl = Segmenter("mdl", edge_marker=True).fit(train)
    assert mdl.segment([["bo", "ne", "ti", "ka", "mi", "so"]]) == [[["bo", "ne", "ti"], ["ka", "mi", "so"]]]
    with pytest.raises(ValueError, match="fit the segmenter first"):
        Segmenter("mdl").boundaries(train)
    with pytest.raises(ValueError, match="no transitions"):          # the paper's threshold has nothing to average
        Segmenter("mdl").fit([["a"], ["b"]])


def test_score_accepts_the_mdl_rule(tmp_path, capsys):
    sequences, _ = saffran([["pa"], ["bi", "ku"], ["go", "la", "tu"], ["da", "ro", "pi"]], utterances=20)
    path = tmp_path / "saffran.txt"
    path.write_text("".join(" ".join("/".join(w) for w in _split(seq)) + "\n" for seq in sequences))
    assert main(["score", str(path), "--format", "words", "--unit-sep", "/", "--rule", "mdl", "--json"]) == 0
    result = json.loads(capsys.readouterr().out)
    assert result["boundary_noedge"] == {"precision": 1.0, "recall": 1.0, "fscore": 1.0}


def _split(sequence):
    """Words of the four-word lexicon above: each begins with pa, bi, go or da."""
    out = []
    for unit in sequence:
        if unit in ("pa", "bi", "go", "da"):
            out.append([])
        out[-1].append(unit)
    return out
