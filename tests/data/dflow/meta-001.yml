study:
    id: 58
    name: synthetic fixture
subject:
    id: 1
    mass: 70.0
    height: 1.79
trial:
    id: 1
    stationary-platform: False
    analog-channel-map:
        Channel1.Anlg: F1Y1
        Channel2.Anlg: F1Y2
        Channel3.Anlg: Front_Left_EMG
        Channel4.Anlg: Front_Left_AccX
    event:
        A: force plate zeroing begins
        B: walking begins
    files:
        mocap: mocap-module-001.txt
        record: record-module-001.txt
        meta: meta-001.yml
