// Shared constants for tests/conventions, lygia style (each guarded so an includer may predefine it).
#ifndef PI
#define PI 3.1415926535897932384626433832795
#endif

#ifndef TWO_PI
#define TWO_PI 6.2831853071795864769252867665590
#endif
