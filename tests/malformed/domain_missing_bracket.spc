# expect: 2:13: expected ']', found 'z'
SYS: y [0,3 z;
