// tests/plugin_libraries/not_a_plugin.cpp: a shared library without Relief's entry point.
extern "C" __attribute__((visibility("default"))) int not_a_relief_plugin() { return 42; }
