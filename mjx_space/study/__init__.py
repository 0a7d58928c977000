"""Studies: registered comparisons over settings that each run as a sweep, in files that follow the data's way.

`spec` (the `studies:` entry, parsed and checked) -> `registration` (the folder's claims and each setting's state,
written before any data) -> `local` or `cluster` (the settings run, in this process or as Dask tasks) -> `data` (the
folder's files read) -> `analysis` (the claims tested, one Holm family; the tables of `tables`) -> `report` (report.md,
report.json) and `figures`; `python -m mjx_space.study` (`__main__`) is the command.
"""
