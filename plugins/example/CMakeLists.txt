# The README's example plugin. Out of tree, the same two lines work after
# find_package(dirtflow) — or build it against this tree with dirtflow_plugin().
dirtflow_plugin(example SOURCES example_plugin.cpp)
