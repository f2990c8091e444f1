// QSS2 lives in qss/qss2.hpp, beside the other methods and their shared core; this header
// keeps the includes of code built on QSS2 working.
#pragma once

#include "qss/qss2.hpp"
