message(STATUS "tests later")
