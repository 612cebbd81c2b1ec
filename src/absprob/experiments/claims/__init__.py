"""The paper's claims: each claim as a record, the measures it reads from a run, the comparisons
it is made of and the rules that turn them into verdicts. May import ``run``, ``stats``, the
registries and the layers below ``experiments``."""
