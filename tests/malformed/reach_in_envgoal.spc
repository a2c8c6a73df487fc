# expect: 4:10: ENVGOAL goals are written '[]<> f'; '<> f' (reach once) is
ENV: e;
SYS: x;
ENVGOAL: <> e;
