# expect: 3:15: 'x' is Boolean: it can be compared only with 0 or 1, found
SYS: x;
SYSGOAL: []<> x = 2;
