find_package(GTest REQUIRED CONFIG)
include(GoogleTest)
