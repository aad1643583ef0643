"""What every subsystem shares (private to primimit): file access, limits, checks.

``fileio`` (bounded reads of regular files, atomic writes), ``text`` (untrusted text and
JSON files, errors naming the line), ``json_fields`` (strict reading of JSON documents by key
path), ``limits`` (the bounds every input is held to: docs/io.md, "Limits"), ``validate``
(coercion and checks of public arguments), ``arrays`` (array type aliases), ``reprs``
(short ``repr`` of result objects) and ``paths`` (output paths checked before work starts).
Nothing here imports another subsystem.
"""
