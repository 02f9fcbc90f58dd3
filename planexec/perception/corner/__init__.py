"""The corner-finder of thesis chapter 3: FINDIMAG (one window) and SRCHIMAG (the search).

One module per block family: :mod:`.histogram` (OPENCLIP, HISTO, SETCLIP, SLICE),
:mod:`.boundary` (STARTCORNER, PERIMETER, FOLLOW, PRUNE), :mod:`.cornfit` (CORNFIT as
the thesis does it), :mod:`.subpixel` (the improved CORNFIT through subpixel edge
positions), :mod:`.matching` (RELINT, COLT), :mod:`.findimag` (INPUT, RECENTER, MORE)
and :mod:`.search` (SEARCH, FOLINE, FOLMATCH).
"""
