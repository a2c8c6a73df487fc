# expect: 3:16: expected ')' to close the '(', found ';'
SYS: x;
SYSINIT: (x & x;
