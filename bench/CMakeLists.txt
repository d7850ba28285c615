# clshade-bench: see bench/main.cpp
