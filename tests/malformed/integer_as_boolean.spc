# expect: 3:15: 'y' is an integer variable with domain [0,4], not a
SYS: y [0,4];
SYSTRANS: [] (y -> y'=0);
