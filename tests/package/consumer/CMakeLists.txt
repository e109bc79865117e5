# A program that embeds hjc, the way a user's project does: either against an
# installed hjc (find_package) or with hjc's sources in its tree
# (add_subdirectory). tests/package/ builds it both ways.
cmake_minimum_required(VERSION 3.25)
project(hjc_consumer LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

set(HJC_CONSUMER_SOURCE "" CACHE PATH "hjc source tree to add_subdirectory() (empty: find_package)")
if(HJC_CONSUMER_SOURCE)
  add_subdirectory(${HJC_CONSUMER_SOURCE} hjc EXCLUDE_FROM_ALL)
else()
  find_package(hjc 0.1 REQUIRED)
endif()

add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE hjc::hjc)
