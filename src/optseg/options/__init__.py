"""Options: the triple, options from human-like segments, and baselines."""
from .human import count_by_label, extract_options, high_level_label
from .option import PolicyOption, SequenceOption, load_options, save_options

__all__ = ["PolicyOption", "SequenceOption", "count_by_label", "extract_options", "high_level_label",
           "load_options", "save_options"]
