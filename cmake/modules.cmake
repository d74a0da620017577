# The module graph, in one place: the modules lowest first, and for each the modules its files
# may include (`#include "vtolpilot/<module>/…"`), which are also what its library links. The
# build runs cmake/check_modules.cmake over the tree before compiling anything, so an include of
# a module not listed here (an upward one, or a new edge nobody agreed on) fails the build.
set(VTOL_MODULES core config state link evaluate hal vision terrain sense flight record loop sim app)

set(VTOL_MODULE_DEPS_core "")
set(VTOL_MODULE_DEPS_config core)
set(VTOL_MODULE_DEPS_state core)
set(VTOL_MODULE_DEPS_link core config state)
set(VTOL_MODULE_DEPS_evaluate core link)
set(VTOL_MODULE_DEPS_hal core config link)
set(VTOL_MODULE_DEPS_vision core config state)
set(VTOL_MODULE_DEPS_terrain core config state vision)
set(VTOL_MODULE_DEPS_sense core config hal)
set(VTOL_MODULE_DEPS_flight core config state sense vision terrain)
set(VTOL_MODULE_DEPS_record core config hal link)
set(VTOL_MODULE_DEPS_loop core config state link hal vision terrain sense flight record)
set(VTOL_MODULE_DEPS_sim core config state link hal vision terrain sense flight record loop)
set(VTOL_MODULE_DEPS_app core config state link evaluate hal vision terrain sense flight record loop sim)
