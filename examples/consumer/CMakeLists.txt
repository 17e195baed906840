# A program outside the source tree that uses an installed indoorfuse:
#   cmake --install build --prefix /opt/indoorfuse
#   cmake -S examples/consumer -B build-consumer -DCMAKE_PREFIX_PATH=/opt/indoorfuse
#   cmake --build build-consumer && build-consumer/consumer
cmake_minimum_required(VERSION 3.22)
project(indoorfuse_consumer LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(indoorfuse 0.1 CONFIG REQUIRED)

add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE indoorfuse::core)
