"""LIGGGHTS 3.8's compiled contact-model whitelist, as observed with Debian's binary.

A `pair_style gran` or `fix wall/gran` whose model combination is not compiled in makes
LIGGGHTS print a multi-line WARNING right after the command (the model still runs). The
table lists, per (normal, tangential) model, the "cohesion/rolling" pairs that did
NOT warn when each of the 180 combinations was given to `liggghts` 3.8.0 one by one
(surface default; options such as tangential_damping do not matter). Each normal model's
module declares its own list (`SubModel.whitelist`).
"""

from __future__ import annotations

from pyliggghts.config.contact import ContactSpec
from pyliggghts.config.registry import family_name, submodels

# (normal, tangential) → "cohesion/rolling ..." that compile without the warning, as each
# normal model's declaration records it
_COMPILED = {(model.keyword, tangential): pairs for model in submodels("normal").values()
             for tangential, pairs in model.whitelist.items()}

WARNING_TEXT = (
    "WARNING: \n"
    "\tThe contact model you specified is not located in any whitelist.\n"
    "\tBecause of this the model will be run in an unoptimized version (increasing runtime by up to 20%).\n"
    "\tIn order to optimize this model you have the following options:\n"
    "\t\t(i)  Run the genAutoExamplesWhitelist.sh script in your LIGGGHTS(R) source folder to automatically "
    "parse the input script\n"
    "\t\t(ii) Add the model combination by hand to your style_contact_model_user.whitelist that can be found "
    "in your LIGGGHTS(R) source folder\n"
    "\tIf you perform one of the steps above LIGGGHTS(R) needs to be recompiled to generate the optimized code.\n"
    "\n"
    " (./src/contact_models.h:364)\n"
)


def is_compiled(spec: ContactSpec) -> bool:
    """True if LIGGGHTS 3.8 has this combination in its whitelist (no warning)."""
    key = (family_name("normal", spec.normal), family_name("tangential", spec.tangential))
    pair = f"{family_name('cohesion', spec.cohesion)}/{family_name('rolling', spec.rolling)}"
    return pair in _COMPILED.get(key, "").split()
