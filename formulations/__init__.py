"""Formulations: one package per problem family, each building symbolic CasADi NLPs and solving them
through :mod:`optigrip.formulations.backend`, with its independent cross-checks beside it.

The package itself is empty on purpose: the families are found by the registry
(:mod:`optigrip.models.registry`, which reads their ``family.py`` declarations), the solve pipeline that
calls them is :mod:`optigrip.pipeline`, and what a family is handed is
:class:`optigrip.formulations.settings.Settings`.
"""
