"""Reading HOA automata for ``automaton from "FILE.hoa"``: the parsed file -> a checked graph.

read.py      the format's rules and the subset sadsl reads: a parsed file -> a HoaGraph
rules.py     the body rules (aliases, states, labels, edges) and the HoaGraph record
labels.py    HOA labels -> predicates and regions over the spec's variables
terminal.py  terminal acceptance of the bound graph (accepting states are sinks)
bind.py      the atomic propositions bound to predicates -> a SymbolicAutomaton
"""

__all__: list[str] = []
