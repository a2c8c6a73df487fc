# expect: 3:10: 'x' is Boolean: it can be compared only with 0 or 1, found
SYS: x;
SYSINIT: x != -1;
