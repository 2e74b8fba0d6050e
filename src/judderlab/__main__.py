"""``python -m judderlab`` — same as the ``judderlab`` console script."""


def _run() -> int:
    from judderlab import cli  # the command line lives in its own package; nothing else imports it

    return cli.main()


raise SystemExit(_run())
