# mice_stats: sample statistics across seeds (mean, standard deviations, Student-t
# intervals, Welch's two-sample test) through Boost.Math.
add_library(mice_stats stats.cpp)
target_link_libraries(mice_stats PUBLIC mice_lib Boost::headers)
