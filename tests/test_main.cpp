// The single Boost.Test main of each suite executable.
#define BOOST_TEST_MODULE lookahead
#include <boost/test/unit_test.hpp>
