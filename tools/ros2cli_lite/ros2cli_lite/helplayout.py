"""ros2cli's help layout for the ``ros2`` parser and its command and verb sub-parsers.

ros2cli lists the commands (and, one level down, the verbs) of a parser in the description
of its "Commands" group, one line per name with its one-line description, names padded to
the longest; the sub-parsers' argument is shown as ``Call `ros2 <command> -h` for more
detailed usage.`` (``Call `ros2 topic <command> -h` ...`` for verbs), in the usage line and
at the end of the group. A sub-parser's description is its one-line description.
"""

from __future__ import annotations

import argparse


def apply_ros2cli_layout(parser: argparse.ArgumentParser) -> None:
    """Lay out the help of ``parser`` and of its sub-parsers, recursively, as ros2cli does.

    Parameters
    ----------
    parser : argparse.ArgumentParser
        A parser whose sub-parsers were added with ``help=`` texts.

    Examples
    --------
    >>> p = argparse.ArgumentParser(
    ...     prog='ros2', formatter_class=argparse.RawDescriptionHelpFormatter)
    >>> sub = p.add_subparsers(title='Commands', dest='command')
    >>> _ = sub.add_parser('topic', help='Various topic related sub-commands')
    >>> _ = sub.add_parser('run', help='Run a package specific executable')
    >>> apply_ros2cli_layout(p)
    >>> print(p.format_help())  # doctest: +NORMALIZE_WHITESPACE
    usage: ros2 [-h] Call `ros2 <command> -h` for more detailed usage. ...
    <BLANKLINE>
    options:
      -h, --help            show this help message and exit
    <BLANKLINE>
    Commands:
      run    Run a package specific executable
      topic  Various topic related sub-commands
    <BLANKLINE>
      Call `ros2 <command> -h` for more detailed usage.
    <BLANKLINE>
    """
    for action in parser._actions:
        if not isinstance(action, argparse._SubParsersAction):
            continue
        helps = {choice.dest: choice.help or '' for choice in action._choices_actions}
        names = sorted(action.choices)
        width = max((len(n) for n in names), default=0)
        description = ''.join(f'{n.ljust(width)}  {helps.get(n, "")}\n' for n in names)
        for group in parser._action_groups:
            if action in group._group_actions:
                group.title = 'Commands'
                group.description = description
        action.metavar = f'Call `{parser.prog} <command> -h` for more detailed usage.'
        action._choices_actions = []        # the names are listed in the description
        for name, sub in action.choices.items():
            if sub.description is None:
                sub.description = helps.get(name) or None
            sub.formatter_class = argparse.RawDescriptionHelpFormatter
            apply_ros2cli_layout(sub)
