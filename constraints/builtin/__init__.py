"""The built-in constraints, one per file; each module registers one name.

Importing this package imports every module in it (the ``aero_opt.constraints`` entry point ``builtin``
names it), so a file dropped in here is found without further registration.
"""

import importlib
import pkgutil

for _module in pkgutil.iter_modules(__path__):
    importlib.import_module(f"{__name__}.{_module.name}")
