"""One module per command: its click definition and its presentation (Report, notes, plots).

The shared options (robot_options, per_configuration, output and symbolic options, the
batch help) are in :mod:`jaccli.commands.options`; :mod:`jaccli.cli` registers each
command on the ``jaccli`` group. Modules here import only click and numpy at load time:
everything heavier is imported inside the command, on the path that needs it.
"""
