# expect: 2:11: expected a number, found 'n'
SYS: y [0,n];
