"""Campaigns: many seeded, judged trials over scene families and faults (issue: campaigns).

Nothing heavy is imported here; see :mod:`planexec.campaign.store` for the results store.
"""
