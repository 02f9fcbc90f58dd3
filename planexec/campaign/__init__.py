"""Campaigns: many seeded, judged trials over scene families and fault sets.

``spec`` reads campaign files (scenes are drawn by :mod:`planexec.families`), ``worker``
runs one trial, ``engines`` runs many (a local process pool, or Ray), ``runner`` runs,
resumes and reruns campaigns into a folder, ``store`` keeps the results, ``figures``
sums them up and ``report`` and ``compare`` show them (docs/campaigns.md). Nothing heavy
is imported here.
"""
