# One GoogleTest executable per module, registered with CTest.
include(GoogleTest)
add_subdirectory(core)
