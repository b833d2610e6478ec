// XDEM style registration: the one table of project fix styles.
// SPDX-License-Identifier: GPL-3.0-or-later
#include "style_registry.h"

#include <map>
#include <string>

#include "lammps.h"
#include "member_access.h"
#include "modify.h"

// Project fix styles. Adding a style = its header here + one table line below.
#include "fix_xdem_conversion.h"
#include "fix_xdem_conduction.h"
#include "fix_xdem_radiation.h"
#include "fix_xdem_couple.h"
#include "fix_xdem_structure.h"

namespace {

using namespace LAMMPS_NS;

// Same type as the private Modify::FixCreator typedef (spelled out because the
// typedef itself is private).
using FixCreatorFn = Fix *(*)(LAMMPS *, int, char **);
using FixMap = std::map<std::string, FixCreatorFn>;

}  // namespace

// Modify::fix_map is private and LIGGGHTS offers no public way to add a style
// at run time: reached through the explicit-instantiation idiom of member_access.h.
struct ModifyFixMapTag {
  using type = FixMap *LAMMPS_NS::Modify::*;
  friend type member_of(ModifyFixMapTag);
};
template struct XdemExpose<ModifyFixMapTag, &LAMMPS_NS::Modify::fix_map>;

namespace {

using namespace LAMMPS_NS;

// The creator signature LIGGGHTS expects: (lmp, narg, arg) -> new fix.
template <class T>
Fix *create_fix(LAMMPS *lmp, int narg, char **arg) {
  return new T(lmp, narg, arg);
}

struct FixStyle {
  const char *name;
  FixCreatorFn create;
};

// One line per project fix style (name as used in `fix ID group <name> ...`).
const FixStyle kFixStyles[] = {
    {"xdem/conversion", &create_fix<FixXdemConversion>},
    {"xdem/conduction", &create_fix<FixXdemConduction>},
    {"xdem/radiation", &create_fix<FixXdemRadiation>},
    {"xdem/couple", &create_fix<FixXdemCouple>},
    {"xdem/structure", &create_fix<FixXdemStructure>},
};

}  // namespace

void xdem_register_styles(LAMMPS_NS::LAMMPS *lmp) {
  if (lmp == nullptr || lmp->modify == nullptr) return;
  FixMap *map = lmp->modify->*member_of(ModifyFixMapTag{});
  if (map == nullptr) return;
  // Assignment, not insert: repeated calls (launcher and preload together)
  // stay harmless, and a project style always wins over a same-named one.
  for (const FixStyle &style : kFixStyles) (*map)[style.name] = style.create;
}
