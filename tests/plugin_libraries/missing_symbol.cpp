// tests/plugin_libraries/missing_symbol.cpp: a library that needs a function nobody defines, as
// one built against another Relief whose functions this program lacks.
#include "renderer/shading/plugin_sdk.h"

namespace relief {
float function_of_another_relief(float x);  // declared, defined nowhere
}

extern "C" __attribute__((visibility("default"))) float uses_it(float x) {
    return relief::function_of_another_relief(x);
}
