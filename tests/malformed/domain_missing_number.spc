# expect: 2:11: expected a number, found ']'
SYS: y [0,];
