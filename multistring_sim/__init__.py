"""multistring_sim: a load hung from a moving support by several strings.

Layers (imports point downwards only): ``physics`` <- ``analysis``, ``motion``, ``logs``
<- ``ros``, ``cli``.  See README.md.
"""

__version__ = '0.1.0'
