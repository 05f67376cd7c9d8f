BEGIN TRANSACTION;
CREATE TABLE episodes (
    id INTEGER PRIMARY KEY,
    participant_id INTEGER NOT NULL REFERENCES participants(id),
    schedule_index INTEGER NOT NULL,
    attempt INTEGER NOT NULL,
    block TEXT NOT NULL,
    condition TEXT NOT NULL,
    practice INTEGER NOT NULL,
    options TEXT NOT NULL,
    env_seed INTEGER NOT NULL,
    assistant_seed INTEGER NOT NULL,
    user_seed INTEGER NOT NULL,
    model_version_id INTEGER REFERENCES model_versions(id),
    task TEXT,
    question TEXT,
    answer TEXT,
    answer_task TEXT,
    status TEXT NOT NULL DEFAULT 'running',
    started REAL NOT NULL,
    ended REAL,
    UNIQUE (participant_id, schedule_index, attempt)
);
INSERT INTO "episodes" VALUES(1,1,0,0,'practice','unassisted',1,'{"dyn_smoothing":0.1,"end_at_goal":false,"fit":{"iterations":1000,"lr":0.05,"method":"auto","param_tol":0.0001,"rel_tol":1e-06},"fixed_theta":0.5,"layout":"paper","layout_seed":0}',2083679832,3939563265,4185785210,NULL,'53','["row 3, column 5, facing east (right)","row 3, column 4, facing east (right)","row 3, column 5, facing north (up)","row 3, column 5, facing south (down)"]','1','53','finished',1.7975510865028035641e+09,1.79755108650460290907e+09);
INSERT INTO "episodes" VALUES(2,1,1,0,'baseline','unassisted',0,'{"dyn_smoothing":0.1,"end_at_goal":false,"fit":{"iterations":1000,"lr":0.05,"method":"auto","param_tol":0.0001,"rel_tol":1e-06},"fixed_theta":0.5,"layout":"paper","layout_seed":0}',2028854884,2668623899,1426569617,NULL,'13','["row 2, column 2, facing east (right)","row 1, column 4, facing east (right)","row 2, column 3, facing south (down)","row 2, column 4, facing east (right)"]','1','13','finished',1.79755108650469827653e+09,1.79755108656991124159e+09);
INSERT INTO "episodes" VALUES(3,1,2,0,'baseline','unassisted',0,'{"dyn_smoothing":0.1,"end_at_goal":false,"fit":{"iterations":1000,"lr":0.05,"method":"auto","param_tol":0.0001,"rel_tol":1e-06},"fixed_theta":0.5,"layout":"paper","layout_seed":0}',3835300069,123991853,2379189701,NULL,'61','["row 1, column 4, facing east (right)","row 4, column 2, facing east (right)","row 2, column 5, facing north (up)","row 4, column 1, facing east (right)"]','3','61','finished',1.79755108657000064846e+09,1.79755108658839082716e+09);
INSERT INTO "episodes" VALUES(4,1,4,0,'baseline','naive_ase',0,'{"dyn_smoothing":0.1,"end_at_goal":false,"fit":{"iterations":1000,"lr":0.05,"method":"auto","param_tol":0.0001,"rel_tol":1e-06},"fixed_theta":0.5,"layout":"paper","layout_seed":0}',2084594875,1619122331,761474953,NULL,'27','["row 1, column 1, facing north (up)","row 3, column 2, facing west (left)","row 4, column 4, facing east (right)","row 2, column 2, facing west (left)"]','3','27','finished',1.79755108658848214149e+09,1.79755108660626721382e+09);
INSERT INTO "episodes" VALUES(5,1,5,0,'baseline','naive_ase',0,'{"dyn_smoothing":0.1,"end_at_goal":false,"fit":{"iterations":1000,"lr":0.05,"method":"auto","param_tol":0.0001,"rel_tol":1e-06},"fixed_theta":0.5,"layout":"paper","layout_seed":0}',1258249797,2416149997,3166019150,NULL,'83','["row 5, column 1, facing west (left)","row 5, column 5, facing east (right)","row 2, column 4, facing north (up)","row 4, column 3, facing east (right)"]','0','83','finished',1.79755108660636067391e+09,1.79755108660770463943e+09);
INSERT INTO "episodes" VALUES(6,2,0,0,'practice','unassisted',1,'{"dyn_smoothing":0.1,"end_at_goal":false,"fit":{"iterations":1000,"lr":0.05,"method":"auto","param_tol":0.0001,"rel_tol":1e-06},"fixed_theta":0.5,"layout":"paper","layout_seed":0}',369571992,1544939151,3514839603,NULL,'60','["row 2, column 4, facing south (down)","row 4, column 1, facing north (up)","row 2, column 5, facing south (down)","row 2, column 5, facing east (right)"]','1','60','finished',1.79755108660776329043e+09,1.79755108660903668406e+09);
INSERT INTO "episodes" VALUES(7,2,1,0,'baseline','naive_ase',0,'{"dyn_smoothing":0.1,"end_at_goal":false,"fit":{"iterations":1000,"lr":0.05,"method":"auto","param_tol":0.0001,"rel_tol":1e-06},"fixed_theta":0.5,"layout":"paper","layout_seed":0}',582607262,954073569,4246380444,NULL,'94','["row 3, column 5, facing east (right)","row 1, column 3, facing south (down)","row 5, column 4, facing south (down)","row 1, column 2, facing west (left)"]','2','94','finished',1.79755108660909318921e+09,1.79755108665087556842e+09);
INSERT INTO "episodes" VALUES(8,2,2,0,'baseline','naive_ase',0,'{"dyn_smoothing":0.1,"end_at_goal":false,"fit":{"iterations":1000,"lr":0.05,"method":"auto","param_tol":0.0001,"rel_tol":1e-06},"fixed_theta":0.5,"layout":"paper","layout_seed":0}',1734722684,1592007562,2188976234,NULL,'10','["row 1, column 3, facing south (down)","row 1, column 2, facing north (up)","row 2, column 5, facing north (up)","row 1, column 2, facing east (right)"]','0','10','finished',1.79755108665096592903e+09,1.79755108665226960183e+09);
INSERT INTO "episodes" VALUES(9,2,4,0,'baseline','unassisted',0,'{"dyn_smoothing":0.1,"end_at_goal":false,"fit":{"iterations":1000,"lr":0.05,"method":"auto","param_tol":0.0001,"rel_tol":1e-06},"fixed_theta":0.5,"layout":"paper","layout_seed":0}',3443324636,3834610989,3238150622,NULL,'17','["row 1, column 4, facing east (right)","row 2, column 5, facing west (left)","row 1, column 5, facing east (right)","row 3, column 2, facing east (right)"]','2','17','finished',1.7975510866523275376e+09,1.79755108668193721776e+09);
INSERT INTO "episodes" VALUES(10,2,5,0,'baseline','unassisted',0,'{"dyn_smoothing":0.1,"end_at_goal":false,"fit":{"iterations":1000,"lr":0.05,"method":"auto","param_tol":0.0001,"rel_tol":1e-06},"fixed_theta":0.5,"layout":"paper","layout_seed":0}',542184245,3065215150,1405020354,NULL,'2','["row 5, column 3, facing north (up)","row 5, column 2, facing west (left)","row 1, column 1, facing south (down)","row 4, column 5, facing north (up)"]','2','2','finished',1.79755108668202543253e+09,1.7975510866833460331e+09);
INSERT INTO "episodes" VALUES(11,1,7,0,'assisted','ase',0,'{"dyn_smoothing":0.1,"end_at_goal":false,"fit":{"iterations":1000,"lr":0.05,"method":"auto","param_tol":0.0001,"rel_tol":1e-06},"fixed_theta":0.5,"layout":"paper","layout_seed":0}',3635264114,1549820199,164268383,1,'74','["row 5, column 3, facing south (down)","row 4, column 4, facing south (down)","row 3, column 2, facing east (right)","row 4, column 5, facing south (down)"]','1','74','finished',1.79755108821800398824e+09,1.79755108821951413151e+09);
INSERT INTO "episodes" VALUES(12,1,8,0,'assisted','ase',0,'{"dyn_smoothing":0.1,"end_at_goal":false,"fit":{"iterations":1000,"lr":0.05,"method":"auto","param_tol":0.0001,"rel_tol":1e-06},"fixed_theta":0.5,"layout":"paper","layout_seed":0}',924388452,2943960967,726194495,1,'54','["row 3, column 4, facing south (down)","row 1, column 5, facing west (left)","row 1, column 4, facing west (left)","row 1, column 3, facing south (down)"]','0','54','finished',1.79755108821957635878e+09,1.7975510882208957672e+09);
INSERT INTO "episodes" VALUES(13,2,7,0,'assisted','ase',0,'{"dyn_smoothing":0.1,"end_at_goal":false,"fit":{"iterations":1000,"lr":0.05,"method":"auto","param_tol":0.0001,"rel_tol":1e-06},"fixed_theta":0.5,"layout":"paper","layout_seed":0}',1146369,2827060129,4287130635,2,'92','["row 5, column 4, facing north (up)","row 3, column 4, facing north (up)","row 1, column 4, facing south (down)","row 3, column 3, facing east (right)"]','0','92','finished',1.79755108822095632553e+09,1.79755108828670454026e+09);
INSERT INTO "episodes" VALUES(14,2,8,0,'assisted','ase',0,'{"dyn_smoothing":0.1,"end_at_goal":false,"fit":{"iterations":1000,"lr":0.05,"method":"auto","param_tol":0.0001,"rel_tol":1e-06},"fixed_theta":0.5,"layout":"paper","layout_seed":0}',2861341665,571552806,1958374152,2,'80','["row 5, column 1, facing north (up)","row 3, column 4, facing south (down)","row 3, column 4, facing west (left)","row 2, column 5, facing south (down)"]','0','80','finished',1.79755108828680753704e+09,1.79755108828812551501e+09);
CREATE TABLE leases (
    study_id INTEGER NOT NULL REFERENCES studies(id),
    pid TEXT NOT NULL,
    owner TEXT NOT NULL,
    host TEXT NOT NULL,
    process INTEGER NOT NULL,
    acquired REAL NOT NULL,
    heartbeat REAL NOT NULL,
    expires REAL NOT NULL,
    PRIMARY KEY (study_id, pid)
);
CREATE TABLE link_keys (
    study_id INTEGER NOT NULL REFERENCES studies(id),
    link_key TEXT NOT NULL,
    created REAL NOT NULL,
    UNIQUE (study_id)
);
INSERT INTO "link_keys" VALUES(1,'0f8ba766b00122b1801e2ec4d806b1b015e438f4cc05977de7ed09823cc50ca0',1.7975511011360256672e+09);
CREATE TABLE model_versions (
    id INTEGER PRIMARY KEY,
    study_id INTEGER NOT NULL REFERENCES studies(id),
    for_participant INTEGER REFERENCES participants(id),
    params TEXT NOT NULL,
    trained_on TEXT NOT NULL,
    losses TEXT NOT NULL,
    artifact BLOB,
    artifact_sha256 TEXT,
    fit_seconds REAL,
    started REAL NOT NULL,
    finished REAL NOT NULL
);
INSERT INTO "model_versions" VALUES(1,1,1,'{"theta":1.0000000000000009e-09}','[2,3,4,5]','[0.5254222120352494,0.5256964483569865,0.5281410359378025,0.5501783048849642,0.6113891934570715,0.7001382819202007,0.7788464510017163,0.8470985608213922,1.3330986573942447]',NULL,NULL,4.29810285568237304687e-01,1.79755108670949816703e+09,1.79755108713930845257e+09);
INSERT INTO "model_versions" VALUES(2,1,2,'{"theta":1.0000000000000009e-09}','[2,3,4,5,7,8,9,10]','[0.5373846336197237,0.537533841063777,0.5388714722170753,0.5513664509467525,0.5872614027107181,0.6380704380907015,0.6826301880457089,0.721719824653516,0.9706771822559591]',NULL,NULL,5.32252550125122070312e-01,1.79755108714012837409e+09,1.79755108767238092415e+09);
CREATE TABLE participant_events (
    id INTEGER PRIMARY KEY,
    study_id INTEGER NOT NULL REFERENCES studies(id),
    pid TEXT NOT NULL,
    kind TEXT NOT NULL,
    data TEXT NOT NULL,
    at REAL NOT NULL
);
INSERT INTO "participant_events" VALUES(1,1,'P01','consent','{"version":1}',1.79755110111250710489e+09);
INSERT INTO "participant_events" VALUES(2,1,'P02','consent_declined','{}',1.79755110113586258888e+09);
CREATE TABLE participants (
    id INTEGER PRIMARY KEY,
    study_id INTEGER NOT NULL REFERENCES studies(id),
    pid TEXT NOT NULL,
    idx INTEGER NOT NULL,
    status TEXT NOT NULL DEFAULT 'active',
    created REAL NOT NULL,
    finished REAL,
    simulated INTEGER NOT NULL DEFAULT 0,
    UNIQUE (study_id, pid),
    UNIQUE (study_id, simulated, idx)
);
INSERT INTO "participants" VALUES(1,1,'sim-000',0,'finished',1.79755108405353450774e+09,1.79755108828829455371e+09,1);
INSERT INTO "participants" VALUES(2,1,'sim-001',1,'finished',1.79755108405417704585e+09,1.79755108828836321832e+09,1);
CREATE TABLE questionnaire_answers (
    id INTEGER PRIMARY KEY,
    participant_id INTEGER NOT NULL REFERENCES participants(id),
    schedule_index INTEGER NOT NULL,
    block TEXT NOT NULL,
    condition TEXT,
    item_index INTEGER NOT NULL,
    item TEXT NOT NULL,
    answer INTEGER NOT NULL,
    answered REAL NOT NULL,
    UNIQUE (participant_id, schedule_index, item_index)
);
INSERT INTO "questionnaire_answers" VALUES(1,1,3,'baseline','unassisted',0,'I was often able to infer my current position and orientation',1,1.79755108436565899849e+09);
INSERT INTO "questionnaire_answers" VALUES(2,1,3,'baseline','unassisted',1,'I often found the guidance helpful',2,1.79755108436565899849e+09);
INSERT INTO "questionnaire_answers" VALUES(3,1,6,'baseline','naive_ase',0,'I was often able to infer my current position and orientation',4,1.79755108436593055718e+09);
INSERT INTO "questionnaire_answers" VALUES(4,1,6,'baseline','naive_ase',1,'I often found the guidance helpful',4,1.79755108436593055718e+09);
INSERT INTO "questionnaire_answers" VALUES(5,2,3,'baseline','naive_ase',0,'I was often able to infer my current position and orientation',3,1.79755108436601901055e+09);
INSERT INTO "questionnaire_answers" VALUES(6,2,3,'baseline','naive_ase',1,'I often found the guidance helpful',1,1.79755108436601901055e+09);
INSERT INTO "questionnaire_answers" VALUES(7,2,6,'baseline','unassisted',0,'I was often able to infer my current position and orientation',2,1.79755108436609387393e+09);
INSERT INTO "questionnaire_answers" VALUES(8,2,6,'baseline','unassisted',1,'I often found the guidance helpful',5,1.79755108436609387393e+09);
INSERT INTO "questionnaire_answers" VALUES(9,1,9,'assisted','ase',0,'I often found the guidance helpful',7,1.79755108713975834846e+09);
INSERT INTO "questionnaire_answers" VALUES(10,2,9,'assisted','ase',0,'I often found the guidance helpful',7,1.79755108768172645571e+09);
CREATE TABLE steps (
    episode_id INTEGER NOT NULL REFERENCES episodes(id),
    t INTEGER NOT NULL,
    ambient TEXT NOT NULL,
    shown TEXT NOT NULL,
    action TEXT NOT NULL,
    reward REAL NOT NULL,
    measures TEXT NOT NULL,
    frame_sent REAL,
    action_at REAL,
    lag_steps INTEGER,
    logged REAL NOT NULL,
    frame INTEGER,
    encode_ms REAL,
    frame_bytes INTEGER,
    key_events INTEGER,
    stale_presses INTEGER,
    wait_ms REAL,
    paused_s REAL,
    PRIMARY KEY (episode_id, t)
);
INSERT INTO "steps" VALUES(1,0,'58','58','2',0.0,'{"at_goal":false,"belief_true":-1.3862944898455956,"distance":1.5}',NULL,NULL,NULL,1.79755108650310897831e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(1,1,'1','1','2',0.0,'{"at_goal":false,"belief_true":-1.6303696423970706,"distance":2.0}',NULL,NULL,NULL,1.79755108650320649145e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(1,2,'25','25','1',0.0,'{"at_goal":false,"belief_true":-1.7717802796289552,"distance":2.0}',NULL,NULL,NULL,1.79755108650325870511e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(1,3,'2','2','2',0.0,'{"at_goal":false,"belief_true":-1.9932385722308164,"distance":1.5}',NULL,NULL,NULL,1.79755108650330924988e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(1,4,'29','29','1',0.0,'{"at_goal":false,"belief_true":-0.2074905776567757,"distance":1.5}',NULL,NULL,NULL,1.79755108650335693361e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(1,5,'44','44','2',0.0,'{"at_goal":false,"belief_true":-0.03203160118613235,"distance":1.0}',NULL,NULL,NULL,1.79755108650341153143e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(1,6,'38','38','2',0.0,'{"at_goal":false,"belief_true":-0.01279148518455564,"distance":0.5}',NULL,NULL,NULL,1.79755108650346040726e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(1,7,'17','17','0',0.0,'{"at_goal":false,"belief_true":-0.24937749936839992,"distance":0.5}',NULL,NULL,NULL,1.79755108650351214409e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(1,8,'40','40','2',10.0,'{"at_goal":true,"belief_true":-0.04006476081171595,"distance":0.0}',NULL,NULL,NULL,1.79755108650356793401e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(1,9,'14','14','3',10.0,'{"at_goal":true,"belief_true":-0.2667814505796393,"distance":0.0}',NULL,NULL,NULL,1.79755108650361514091e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(1,10,'66','66','3',10.0,'{"at_goal":true,"belief_true":-0.011613825663410626,"distance":0.0}',NULL,NULL,NULL,1.79755108650365805623e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(1,11,'66','66','3',10.0,'{"at_goal":true,"belief_true":-0.016559828250886532,"distance":0.0}',NULL,NULL,NULL,1.79755108650370144839e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(1,12,'40','40','3',10.0,'{"at_goal":true,"belief_true":-0.029035149019676076,"distance":0.0}',NULL,NULL,NULL,1.79755108650374507907e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(1,13,'48','48','3',10.0,'{"at_goal":true,"belief_true":-0.03727976205773764,"distance":0.0}',NULL,NULL,NULL,1.79755108650378823279e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(1,14,'14','14','3',10.0,'{"at_goal":true,"belief_true":-0.26377985912432766,"distance":0.0}',NULL,NULL,NULL,1.79755108650385093688e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(1,15,'14','14','1',0.0,'{"at_goal":false,"belief_true":-0.49425595359543273,"distance":0.0}',NULL,NULL,NULL,1.79755108650389719016e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(1,16,'70','70','0',10.0,'{"at_goal":true,"belief_true":-0.03418945178046884,"distance":0.0}',NULL,NULL,NULL,1.79755108650393986705e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(1,17,'14','14','3',10.0,'{"at_goal":true,"belief_true":-0.260961538015537,"distance":0.0}',NULL,NULL,NULL,1.79755108650398230554e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(1,18,'40','40','3',10.0,'{"at_goal":true,"belief_true":-0.02855237138515565,"distance":0.0}',NULL,NULL,NULL,1.79755108650402545926e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(1,19,'66','66','3',10.0,'{"at_goal":true,"belief_true":-0.01657740375896566,"distance":0.0}',NULL,NULL,NULL,1.79755108650406718252e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(1,20,'14','14','3',10.0,'{"at_goal":true,"belief_true":-0.24237044546394326,"distance":0.0}',NULL,NULL,NULL,1.79755108650410962102e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(1,21,'48','48','3',10.0,'{"at_goal":true,"belief_true":-0.052438043747086605,"distance":0.0}',NULL,NULL,NULL,1.79755108650415182111e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(1,22,'48','48','3',10.0,'{"at_goal":true,"belief_true":-0.0788300149655976,"distance":0.0}',NULL,NULL,NULL,1.7975510865041933059e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(1,23,'40','40','3',10.0,'{"at_goal":true,"belief_true":-0.045684373131720024,"distance":0.0}',NULL,NULL,NULL,1.79755108650423502916e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(1,24,'48','48','3',10.0,'{"at_goal":true,"belief_true":-0.05354015961737835,"distance":0.0}',NULL,NULL,NULL,1.79755108650427842141e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(2,0,'56','56','3',0.0,'{"at_goal":false,"belief_true":-0.6931473810119249,"distance":1.0}',NULL,NULL,NULL,1.7975510865047602654e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(2,1,'4','4','3',0.0,'{"at_goal":false,"belief_true":-0.9164914447147687,"distance":1.0}',NULL,NULL,NULL,1.79755108650481033329e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(2,2,'30','30','3',0.0,'{"at_goal":false,"belief_true":-0.7152151652058563,"distance":1.0}',NULL,NULL,NULL,1.79755108650487756727e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(2,3,'4','4','2',0.0,'{"at_goal":false,"belief_true":-0.9384482196526225,"distance":0.5}',NULL,NULL,NULL,1.79755108650492215153e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(2,4,'25','25','1',0.0,'{"at_goal":false,"belief_true":-1.1299857043046977,"distance":0.5}',NULL,NULL,NULL,1.79755108650496649744e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(2,5,'51','51','1',0.0,'{"at_goal":false,"belief_true":-0.2992854849594302,"distance":0.5}',NULL,NULL,NULL,1.79755108650500917437e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(2,6,'35','35','1',0.0,'{"at_goal":false,"belief_true":-0.030916110681015185,"distance":0.5}',NULL,NULL,NULL,1.79755108650505304335e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(2,7,'55','55','2',0.0,'{"at_goal":false,"belief_true":-0.005130549156939557,"distance":0.0}',NULL,NULL,NULL,1.79755108650509500501e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(2,8,'54','54','1',0.0,'{"at_goal":false,"belief_true":-0.0050005985725989355,"distance":0.0}',NULL,NULL,NULL,1.79755108650513672824e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(2,9,'25','25','1',10.0,'{"at_goal":true,"belief_true":-0.2134577659971364,"distance":0.0}',NULL,NULL,NULL,1.79755108650517868998e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(2,10,'4','4','3',10.0,'{"at_goal":true,"belief_true":-0.4427369082642736,"distance":0.0}',NULL,NULL,NULL,1.79755108650522065164e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(2,11,'35','35','3',10.0,'{"at_goal":true,"belief_true":-0.03616438572107139,"distance":0.0}',NULL,NULL,NULL,1.79755108656885766987e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(2,12,'4','4','3',10.0,'{"at_goal":true,"belief_true":-0.26190727464306107,"distance":0.0}',NULL,NULL,NULL,1.79755108656898689263e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(2,13,'30','30','3',10.0,'{"at_goal":true,"belief_true":-0.03733665024710153,"distance":0.0}',NULL,NULL,NULL,1.79755108656903505323e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(2,14,'30','30','3',10.0,'{"at_goal":true,"belief_true":-0.04963351685754458,"distance":0.0}',NULL,NULL,NULL,1797551086.56908,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(2,15,'4','4','3',10.0,'{"at_goal":true,"belief_true":-0.27534134794666976,"distance":0.0}',NULL,NULL,NULL,1.79755108656915593146e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(2,16,'35','35','3',10.0,'{"at_goal":true,"belief_true":-0.039993443341793,"distance":0.0}',NULL,NULL,NULL,1.79755108656920242304e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(2,17,'4','4','3',10.0,'{"at_goal":true,"belief_true":-0.2657264141864193,"distance":0.0}',NULL,NULL,NULL,1.79755108656926465039e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(2,18,'30','30','3',10.0,'{"at_goal":true,"belief_true":-0.05085914513464229,"distance":0.0}',NULL,NULL,NULL,1.79755108656931662566e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(2,19,'35','35','3',10.0,'{"at_goal":true,"belief_true":-0.03849402990508022,"distance":0.0}',NULL,NULL,NULL,1.79755108656936216354e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(2,20,'56','56','3',10.0,'{"at_goal":true,"belief_true":-0.03332257804254346,"distance":0.0}',NULL,NULL,NULL,1.79755108656940603252e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(2,21,'4','4','2',0.0,'{"at_goal":false,"belief_true":-0.25907280467494687,"distance":0.5}',NULL,NULL,NULL,1.79755108656945037847e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(2,22,'77','77','1',0.0,'{"at_goal":false,"belief_true":-0.18051234459341203,"distance":0.5}',NULL,NULL,NULL,1.79755108656949639319e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(2,23,'9','9','1',0.0,'{"at_goal":false,"belief_true":-0.41238663523515307,"distance":0.5}',NULL,NULL,NULL,1.79755108656953978534e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(2,24,'3','3','0',0.0,'{"at_goal":false,"belief_true":-0.641865392594644,"distance":0.5}',NULL,NULL,NULL,1.79755108656958365442e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(3,0,'22','22','0',0.0,'{"at_goal":false,"belief_true":-4.545851086562214,"distance":1.0}',NULL,NULL,NULL,1.79755108657006788253e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(3,1,'77','77','1',0.0,'{"at_goal":false,"belief_true":-2.9587880576496133,"distance":1.0}',NULL,NULL,NULL,1.79755108657011771202e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(3,2,'48','48','2',0.0,'{"at_goal":false,"belief_true":-0.5882466749970066,"distance":0.75}',NULL,NULL,NULL,1.7975510865701668263e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(3,3,'73','73','2',0.0,'{"at_goal":false,"belief_true":-0.008923854323027669,"distance":0.5}',NULL,NULL,NULL,1.79755108657021474838e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(3,4,'72','72','2',0.0,'{"at_goal":false,"belief_true":-0.0025129036850932707,"distance":0.25}',NULL,NULL,NULL,1.79755108657026267055e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(3,5,'51','51','1',0.0,'{"at_goal":false,"belief_true":-0.048799913316206034,"distance":0.25}',NULL,NULL,NULL,1.79755108657031178478e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(3,6,'41','41','2',0.0,'{"at_goal":false,"belief_true":-0.010596823304691583,"distance":0.0}',NULL,NULL,NULL,1.79755108657035589216e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(3,7,'62','62','1',10.0,'{"at_goal":true,"belief_true":-0.005027870386995481,"distance":0.0}',NULL,NULL,NULL,1.79755108657040071481e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(3,8,'68','68','3',10.0,'{"at_goal":true,"belief_true":-0.007490786863561638,"distance":0.0}',NULL,NULL,NULL,1.79755108657044553759e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(3,9,'68','68','3',10.0,'{"at_goal":true,"belief_true":-0.014925487272072768,"distance":0.0}',NULL,NULL,NULL,1.79755108657048940658e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(3,10,'47','47','3',10.0,'{"at_goal":true,"belief_true":-0.029739746298534042,"distance":0.0}',NULL,NULL,NULL,1.79755108657053399084e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(3,11,'47','47','3',10.0,'{"at_goal":true,"belief_true":-0.04451622950521017,"distance":0.0}',NULL,NULL,NULL,1.79755108657057738308e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(3,12,'47','47','3',10.0,'{"at_goal":true,"belief_true":-0.05925447304079845,"distance":0.0}',NULL,NULL,NULL,1.79755108657062101368e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(3,13,'47','47','2',0.0,'{"at_goal":false,"belief_true":-0.07395401032574322,"distance":0.25}',NULL,NULL,NULL,1.7975510865706641674e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(3,14,'45','45','0',0.0,'{"at_goal":false,"belief_true":-0.02311342118094961,"distance":0.25}',NULL,NULL,NULL,1.79755108657071185117e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(3,15,'37','37','0',0.0,'{"at_goal":false,"belief_true":-0.0112297149846039,"distance":0.25}',NULL,NULL,NULL,1.79755108657075643539e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(3,16,'41','41','2',0.0,'{"at_goal":false,"belief_true":-0.010209052442328836,"distance":0.0}',NULL,NULL,NULL,1.79755108657079958915e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(3,17,'77','77','0',0.0,'{"at_goal":false,"belief_true":-0.046756211883559384,"distance":0.0}',NULL,NULL,NULL,1.79755108657086491589e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(3,18,'46','46','0',10.0,'{"at_goal":true,"belief_true":-0.00969645935906538,"distance":0.0}',NULL,NULL,NULL,1.7975510865709106922e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(3,19,'47','47','3',10.0,'{"at_goal":true,"belief_true":-0.014995027849425968,"distance":0.0}',NULL,NULL,NULL,1.79755108657095479963e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(3,20,'42','42','3',10.0,'{"at_goal":true,"belief_true":-0.022594483045017322,"distance":0.0}',NULL,NULL,NULL,1.79755108657099795348e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(3,21,'47','47','3',10.0,'{"at_goal":true,"belief_true":-0.02994123335506016,"distance":0.0}',NULL,NULL,NULL,1.79755108657104063036e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(3,22,'42','42','3',10.0,'{"at_goal":true,"belief_true":-0.037517883876212244,"distance":0.0}',NULL,NULL,NULL,1.79755108657108306885e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(3,23,'16','16','3',10.0,'{"at_goal":true,"belief_true":-0.26297716287058037,"distance":0.0}',NULL,NULL,NULL,1.79755108658791494372e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(3,24,'47','47','3',10.0,'{"at_goal":true,"belief_true":-0.06311224148884653,"distance":0.0}',NULL,NULL,NULL,1.79755108658807611458e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(4,0,'77','77','1',0.0,'{"at_goal":false,"belief_true":-2.995732284826562,"distance":1.0}',NULL,NULL,NULL,1.79755108658855342865e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(4,1,'57','5','1',0.0,'{"at_goal":false,"belief_true":-3.121555788981655,"distance":1.0}',NULL,NULL,NULL,1.79755108658860421181e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(4,2,'37','63','2',0.0,'{"at_goal":false,"belief_true":-0.24787584875252744,"distance":0.5}',NULL,NULL,NULL,1.79755108658865046496e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(4,3,'38','64','0',0.0,'{"at_goal":false,"belief_true":-0.00953349405432169,"distance":0.5}',NULL,NULL,NULL,1.79755108658870697019e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(4,4,'58','58','2',0.0,'{"at_goal":false,"belief_true":-0.007524402234092342,"distance":0.0}',NULL,NULL,NULL,1.79755108658876013756e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(4,5,'53','53','0',10.0,'{"at_goal":true,"belief_true":-0.005012523587289319,"distance":0.0}',NULL,NULL,NULL,1.79755108658880329128e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(4,6,'57','5','3',10.0,'{"at_goal":true,"belief_true":-0.2138094898367866,"distance":0.0}',NULL,NULL,NULL,1.79755108658886528011e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(4,7,'31','5','3',10.0,'{"at_goal":true,"belief_true":-0.41363155540502916,"distance":0.0}',NULL,NULL,NULL,1.79755108658890986445e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(4,8,'31','5','1',0.0,'{"at_goal":false,"belief_true":-0.6065224571250285,"distance":0.0}',NULL,NULL,NULL,1.79755108658895325661e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(4,9,'53','1','1',0.0,'{"at_goal":false,"belief_true":-0.8401205833607408,"distance":0.0}',NULL,NULL,NULL,1.79755108658899641037e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(4,10,'7','59','1',0.0,'{"at_goal":false,"belief_true":-0.05424365888507854,"distance":0.0}',NULL,NULL,NULL,1.79755108658903908725e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(4,11,'63','63','1',10.0,'{"at_goal":true,"belief_true":-0.007866201336644396,"distance":0.0}',NULL,NULL,NULL,1.79755108658908247954e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(4,12,'5','5','3',10.0,'{"at_goal":true,"belief_true":-0.2162095803193811,"distance":0.0}',NULL,NULL,NULL,1.79755108658912587165e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(4,13,'57','5','3',10.0,'{"at_goal":true,"belief_true":-0.41569506267897616,"distance":0.0}',NULL,NULL,NULL,1.79755108658916854858e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(4,14,'31','57','3',10.0,'{"at_goal":true,"belief_true":-0.018532343514496397,"distance":0.0}',NULL,NULL,NULL,1.79755108658921217918e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(4,15,'57','5','3',10.0,'{"at_goal":true,"belief_true":-0.22754671411334026,"distance":0.0}',NULL,NULL,NULL,1.79755108660538864134e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(4,16,'5','57','3',10.0,'{"at_goal":true,"belief_true":-0.02948293945289393,"distance":0.0}',NULL,NULL,NULL,1.79755108660557365416e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(4,17,'5','5','3',10.0,'{"at_goal":true,"belief_true":-0.2384693398921538,"distance":0.0}',NULL,NULL,NULL,1.79755108660562157633e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(4,18,'5','5','3',10.0,'{"at_goal":true,"belief_true":-0.43839630154740483,"distance":0.0}',NULL,NULL,NULL,1.79755108660566616058e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(4,19,'57','57','3',10.0,'{"at_goal":true,"belief_true":-0.04760787065095884,"distance":0.0}',NULL,NULL,NULL,1.79755108660571169855e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(4,20,'31','57','3',10.0,'{"at_goal":true,"belief_true":-0.05246141668261428,"distance":0.0}',NULL,NULL,NULL,1.79755108660576438904e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(4,21,'57','57','3',10.0,'{"at_goal":true,"belief_true":-0.05730224139562545,"distance":0.0}',NULL,NULL,NULL,1.79755108660580849647e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(4,22,'57','5','3',10.0,'{"at_goal":true,"belief_true":-0.2662161961255336,"distance":0.0}',NULL,NULL,NULL,1.79755108660587310789e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(4,23,'57','57','3',10.0,'{"at_goal":true,"belief_true":-0.06802906521204677,"distance":0.0}',NULL,NULL,NULL,1.7975510866059174538e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(4,24,'5','57','3',10.0,'{"at_goal":true,"belief_true":-0.07282866231823903,"distance":0.0}',NULL,NULL,NULL,1.79755108660596013073e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(5,0,'5','57','2',0.0,'{"at_goal":false,"belief_true":-1.098612379788058,"distance":0.75}',NULL,NULL,NULL,1.79755108660643434523e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(5,1,'36','62','2',0.0,'{"at_goal":false,"belief_true":-0.014778611847438228,"distance":0.5}',NULL,NULL,NULL,1.79755108660648536683e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(5,2,'67','15','2',0.0,'{"at_goal":false,"belief_true":-0.24161139321050307,"distance":0.25}',NULL,NULL,NULL,1.79755108660653066627e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(5,3,'46','20','1',0.0,'{"at_goal":false,"belief_true":-0.4427327388666562,"distance":0.25}',NULL,NULL,NULL,1.79755108660657405856e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(5,4,'51','51','0',0.0,'{"at_goal":false,"belief_true":-0.16445232201128301,"distance":0.25}',NULL,NULL,NULL,1.79755108660661816599e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(5,5,'20','20','2',0.0,'{"at_goal":false,"belief_true":-0.36768385023328687,"distance":0.0}',NULL,NULL,NULL,1.79755108660666179654e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(5,6,'51','77','1',10.0,'{"at_goal":true,"belief_true":-0.21055411178172023,"distance":0.0}',NULL,NULL,NULL,1.79755108660670518869e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(5,7,'25','25','1',0.0,'{"at_goal":false,"belief_true":-0.41363277271817234,"distance":0.0}',NULL,NULL,NULL,1.79755108660674786571e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(5,8,'41','15','1',0.0,'{"at_goal":false,"belief_true":-0.6437976784417172,"distance":0.0}',NULL,NULL,NULL,1.79755108660679101947e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(5,9,'47','21','0',0.0,'{"at_goal":false,"belief_true":-0.879355712398695,"distance":0.0}',NULL,NULL,NULL,1.7975510866068515778e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(5,10,'28','15','2',0.0,'{"at_goal":false,"belief_true":-1.1141899307275436,"distance":0.25}',NULL,NULL,NULL,1.79755108660689640045e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(5,11,'10','62','1',0.0,'{"at_goal":false,"belief_true":-0.062441480367786184,"distance":0.25}',NULL,NULL,NULL,1.79755108660694241529e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(5,12,'16','68','1',0.0,'{"at_goal":false,"belief_true":-0.00793052533356109,"distance":0.25}',NULL,NULL,NULL,1.79755108660698533062e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(5,13,'46','20','2',0.0,'{"at_goal":false,"belief_true":-0.21662434587931667,"distance":0.0}',NULL,NULL,NULL,1.79755108660702776907e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(5,14,'77','25','1',10.0,'{"at_goal":true,"belief_true":-0.41598818084660394,"distance":0.0}',NULL,NULL,NULL,1797551086.60708,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(5,15,'77','51','3',10.0,'{"at_goal":true,"belief_true":-0.1577716237343303,"distance":0.0}',NULL,NULL,NULL,1.79755108660712289809e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(5,16,'51','25','2',10.0,'{"at_goal":true,"belief_true":-0.36640655329271254,"distance":0.0}',NULL,NULL,NULL,1.79755108660717773444e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(5,17,'51','77','0',0.0,'{"at_goal":false,"belief_true":-0.29584039285066255,"distance":0.0}',NULL,NULL,NULL,1.79755108660722136499e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(5,18,'25','77','1',10.0,'{"at_goal":true,"belief_true":-0.11816261235361258,"distance":0.0}',NULL,NULL,NULL,1.79755108660726356508e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(5,19,'51','25','3',10.0,'{"at_goal":true,"belief_true":-0.32474969373172335,"distance":0.0}',NULL,NULL,NULL,1.79755108660730600353e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(5,20,'25','77','2',10.0,'{"at_goal":true,"belief_true":-0.17396250429355398,"distance":0.0}',NULL,NULL,NULL,1.79755108660734844207e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(5,21,'77','51','0',0.0,'{"at_goal":false,"belief_true":-0.21978205734657053,"distance":0.0}',NULL,NULL,NULL,1.79755108660740756986e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(5,22,'51','77','1',10.0,'{"at_goal":true,"belief_true":-0.14620639648955835,"distance":0.0}',NULL,NULL,NULL,1.79755108660745120045e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(5,23,'51','25','2',10.0,'{"at_goal":true,"belief_true":-0.35292708659375727,"distance":0.0}',NULL,NULL,NULL,1.79755108660749745369e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(5,24,'77','77','3',10.0,'{"at_goal":true,"belief_true":-0.2524607801045662,"distance":0.0}',NULL,NULL,NULL,1.79755108660754036901e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(6,0,'9','9','0',0.0,'{"at_goal":false,"belief_true":-4.630845416511967,"distance":1.0}',NULL,NULL,NULL,1.79755108660782074924e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(6,1,'3','3','0',0.0,'{"at_goal":false,"belief_true":-4.651829203785747,"distance":1.0}',NULL,NULL,NULL,1.79755108660788846018e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(6,2,'59','59','1',0.0,'{"at_goal":false,"belief_true":-1.4163852596325217,"distance":1.0}',NULL,NULL,NULL,1.79755108660793352123e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(6,3,'3','3','2',0.0,'{"at_goal":false,"belief_true":-1.645364431922748,"distance":1.2}',NULL,NULL,NULL,1.79755108660797691347e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(6,4,'25','25','0',0.0,'{"at_goal":false,"belief_true":-1.785233079841675,"distance":1.2}',NULL,NULL,NULL,1.79755108660802030567e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(6,5,'46','46','2',0.0,'{"at_goal":false,"belief_true":-0.15318159627669958,"distance":1.0}',NULL,NULL,NULL,1.79755108660806226733e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(6,6,'53','53','2',0.0,'{"at_goal":false,"belief_true":-0.005793936138111189,"distance":0.8}',NULL,NULL,NULL,1.79755108660810494422e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(6,7,'0','0','1',0.0,'{"at_goal":false,"belief_true":-0.23181808518968428,"distance":0.8}',NULL,NULL,NULL,1.79755108660814714432e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(6,8,'77','77','0',0.0,'{"at_goal":false,"belief_true":-0.10364514859335672,"distance":0.8}',NULL,NULL,NULL,1.7975510866081914901e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(6,9,'38','38','0',0.0,'{"at_goal":false,"belief_true":-0.013732027221143861,"distance":0.8}',NULL,NULL,NULL,1.79755108660823345189e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(6,10,'43','43','2',0.0,'{"at_goal":false,"belief_true":-0.02024906910022195,"distance":0.6}',NULL,NULL,NULL,1.79755108660827517515e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(6,11,'63','63','2',0.0,'{"at_goal":false,"belief_true":-0.007604950492287932,"distance":0.4}',NULL,NULL,NULL,1.7975510866083176136e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(6,12,'68','68','2',0.0,'{"at_goal":false,"belief_true":-0.007509995316095974,"distance":0.2}',NULL,NULL,NULL,1.79755108660836362835e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(6,13,'47','47','1',0.0,'{"at_goal":false,"belief_true":-0.01496260301018526,"distance":0.2}',NULL,NULL,NULL,1.79755108660840487479e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(6,14,'67','67','2',0.0,'{"at_goal":false,"belief_true":-0.0050497579694630534,"distance":0.0}',NULL,NULL,NULL,1.79755108660844755167e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(6,15,'51','51','1',10.0,'{"at_goal":true,"belief_true":-0.046521704024441224,"distance":0.0}',NULL,NULL,NULL,1.79755108660848951342e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(6,16,'10','10','3',10.0,'{"at_goal":true,"belief_true":-0.2737567072858704,"distance":0.0}',NULL,NULL,NULL,1.79755108660853147508e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(6,17,'36','36','3',10.0,'{"at_goal":true,"belief_true":-0.031394218634230864,"distance":0.0}',NULL,NULL,NULL,1.79755108660857319835e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(6,18,'29','29','3',10.0,'{"at_goal":true,"belief_true":-0.024297842880032894,"distance":0.0}',NULL,NULL,NULL,1.79755108660861444474e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(6,19,'29','29','3',10.0,'{"at_goal":true,"belief_true":-0.036628241708742904,"distance":0.0}',NULL,NULL,NULL,1.79755108660865592961e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(6,20,'10','10','0',0.0,'{"at_goal":false,"belief_true":-0.26236993548360754,"distance":0.0}',NULL,NULL,NULL,1.79755108660869741439e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(6,21,'25','25','1',10.0,'{"at_goal":true,"belief_true":-0.45914174770536054,"distance":0.0}',NULL,NULL,NULL,1.79755108660873889926e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(6,22,'29','29','3',10.0,'{"at_goal":true,"belief_true":-0.07692363002628433,"distance":0.0}',NULL,NULL,NULL,1.79755108660878133771e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(6,23,'29','29','3',10.0,'{"at_goal":true,"belief_true":-0.08911597933171089,"distance":0.0}',NULL,NULL,NULL,1.79755108660882329937e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(6,24,'29','29','3',10.0,'{"at_goal":true,"belief_true":-0.10127530114793326,"distance":0.0}',NULL,NULL,NULL,1.79755108660887837407e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(7,0,'34','60','2',0.0,'{"at_goal":false,"belief_true":-1.3862945509358706,"distance":0.75}',NULL,NULL,NULL,1.79755108660915303227e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(7,1,'34','13','2',0.0,'{"at_goal":false,"belief_true":-1.63368582803899,"distance":0.5}',NULL,NULL,NULL,1.79755108660920381543e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(7,2,'44','70','2',0.0,'{"at_goal":false,"belief_true":-0.046607219029364266,"distance":0.25}',NULL,NULL,NULL,1.79755108664933347696e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(7,3,'75','23','2',10.0,'{"at_goal":true,"belief_true":-0.2531181393146458,"distance":0.0}',NULL,NULL,NULL,1.79755108664954352378e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(7,4,'25','77','3',10.0,'{"at_goal":true,"belief_true":-0.1644912803775691,"distance":0.0}',NULL,NULL,NULL,1.7975510866496083736e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(7,5,'25','77','3',10.0,'{"at_goal":true,"belief_true":-0.2103387947386146,"distance":0.0}',NULL,NULL,NULL,1.79755108664965391161e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(7,6,'25','51','2',10.0,'{"at_goal":true,"belief_true":-0.2560484682846882,"distance":0.0}',NULL,NULL,NULL,1.79755108664970731733e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(7,7,'51','77','2',10.0,'{"at_goal":true,"belief_true":-0.3016142980107588,"distance":0.0}',NULL,NULL,NULL,1797551086.64975,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(7,8,'51','25','3',10.0,'{"at_goal":true,"belief_true":-0.5097977990796019,"distance":0.0}',NULL,NULL,NULL,1.79755108664979386325e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(7,9,'51','77','1',0.0,'{"at_goal":false,"belief_true":-0.4000485540638081,"distance":0.0}',NULL,NULL,NULL,1.7975510866498572827e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(7,10,'74','74','0',10.0,'{"at_goal":true,"belief_true":-0.007404289990510904,"distance":0.0}',NULL,NULL,NULL,1.79755108664991712563e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(7,11,'51','51','3',10.0,'{"at_goal":true,"belief_true":-0.04662858429761085,"distance":0.0}',NULL,NULL,NULL,1.79755108664996409413e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(7,12,'25','51','2',10.0,'{"at_goal":true,"belief_true":-0.09280284096044755,"distance":0.0}',NULL,NULL,NULL,1.79755108665000820156e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(7,13,'77','51','1',0.0,'{"at_goal":false,"belief_true":-0.13885364729016336,"distance":0.0}',NULL,NULL,NULL,1.79755108665005254751e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(7,14,'48','22','0',10.0,'{"at_goal":true,"belief_true":-0.34258127024859597,"distance":0.0}',NULL,NULL,NULL,1.79755108665011906622e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(7,15,'25','51','3',10.0,'{"at_goal":true,"belief_true":-0.23061050484885603,"distance":0.0}',NULL,NULL,NULL,1.79755108665016841889e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(7,16,'51','25','2',10.0,'{"at_goal":true,"belief_true":-0.43902492963067896,"distance":0.0}',NULL,NULL,NULL,1.79755108665021109577e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(7,17,'51','25','3',10.0,'{"at_goal":true,"belief_true":-0.6371997602531678,"distance":0.0}',NULL,NULL,NULL,1.79755108665025496476e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(7,18,'25','51','3',10.0,'{"at_goal":true,"belief_true":-0.426648940980076,"distance":0.0}',NULL,NULL,NULL,1.79755108665029716486e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(7,19,'25','77','0',0.0,'{"at_goal":false,"belief_true":-0.4716161343574856,"distance":0.0}',NULL,NULL,NULL,1.79755108665034031871e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(7,20,'24','76','1',10.0,'{"at_goal":true,"belief_true":-0.0039825308456169495,"distance":0.0}',NULL,NULL,NULL,1.7975510866503827572e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(7,21,'77','51','3',10.0,'{"at_goal":true,"belief_true":-0.046473340310217326,"distance":0.0}',NULL,NULL,NULL,1.79755108665042877191e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(7,22,'77','77','3',10.0,'{"at_goal":true,"belief_true":-0.0926480025253329,"distance":0.0}',NULL,NULL,NULL,1.79755108665047144884e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(7,23,'51','51','3',10.0,'{"at_goal":true,"belief_true":-0.13869923227935654,"distance":0.0}',NULL,NULL,NULL,1.79755108665051341063e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(7,24,'77','77','2',10.0,'{"at_goal":true,"belief_true":-0.18462156630182958,"distance":0.0}',NULL,NULL,NULL,1.79755108665055966373e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(8,0,'15','67','1',0.0,'{"at_goal":false,"belief_true":-1.0986124209391486,"distance":1.0}',NULL,NULL,NULL,1.79755108665103435511e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(8,1,'77','25','1',0.0,'{"at_goal":false,"belief_true":-1.2804712227550836,"distance":1.0}',NULL,NULL,NULL,1.79755108665108370778e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(8,2,'57','57','2',0.0,'{"at_goal":false,"belief_true":-0.03148483320770179,"distance":0.75}',NULL,NULL,NULL,1.79755108665112781529e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(8,3,'52','0','2',0.0,'{"at_goal":false,"belief_true":-0.25835385834615376,"distance":0.5}',NULL,NULL,NULL,1.79755108665117144589e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(8,4,'51','51','1',0.0,'{"at_goal":false,"belief_true":-0.16686343512245405,"distance":0.5}',NULL,NULL,NULL,1.79755108665121412277e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(8,5,'27','53','2',0.0,'{"at_goal":false,"belief_true":-0.005873284214179764,"distance":0.25}',NULL,NULL,NULL,1.79755108665125751493e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(8,6,'28','54','2',0.0,'{"at_goal":false,"belief_true":-0.005004295500152578,"distance":0.0}',NULL,NULL,NULL,1.79755108665130257611e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(8,7,'29','3','1',10.0,'{"at_goal":true,"belief_true":-0.23100270867840855,"distance":0.0}',NULL,NULL,NULL,1.79755108665134549143e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(8,8,'42','59','3',10.0,'{"at_goal":true,"belief_true":-0.01687640416839864,"distance":0.0}',NULL,NULL,NULL,1.79755108665138840676e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(8,9,'44','7','3',10.0,'{"at_goal":true,"belief_true":-0.2525995037766906,"distance":0.0}',NULL,NULL,NULL,1.79755108665143036842e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(8,10,'42','59','3',10.0,'{"at_goal":true,"belief_true":-0.03356065422185672,"distance":0.0}',NULL,NULL,NULL,1.79755108665147614473e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(8,11,'42','59','3',10.0,'{"at_goal":true,"belief_true":-0.040928994212309666,"distance":0.0}',NULL,NULL,NULL,1.79755108665151834492e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(8,12,'44','7','2',0.0,'{"at_goal":false,"belief_true":-0.2765903563093737,"distance":0.25}',NULL,NULL,NULL,1.79755108665156126024e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(8,13,'12','64','1',0.0,'{"at_goal":false,"belief_true":-0.017832190483080934,"distance":0.25}',NULL,NULL,NULL,1.79755108665160346029e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(8,14,'58','58','1',0.0,'{"at_goal":false,"belief_true":-0.007586709034425043,"distance":0.25}',NULL,NULL,NULL,1.79755108665164613722e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(8,15,'46','2','2',0.0,'{"at_goal":false,"belief_true":-0.23340244315440195,"distance":0.0}',NULL,NULL,NULL,1.79755108665168833728e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(8,16,'77','77','1',0.0,'{"at_goal":false,"belief_true":-0.15067323431244017,"distance":0.0}',NULL,NULL,NULL,1.7975510866517312526e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(8,17,'29','3','1',10.0,'{"at_goal":true,"belief_true":-0.3808380919922776,"distance":0.0}',NULL,NULL,NULL,1.79755108665178418162e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(8,18,'42','7','3',10.0,'{"at_goal":true,"belief_true":-0.6329217870363939,"distance":0.0}',NULL,NULL,NULL,1.79755108665184211731e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(8,19,'59','7','2',0.0,'{"at_goal":false,"belief_true":-0.8945205719607952,"distance":0.25}',NULL,NULL,NULL,1.79755108665188765527e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(8,20,'64','64','2',0.0,'{"at_goal":false,"belief_true":-0.08050625789972754,"distance":0.5}',NULL,NULL,NULL,1.7975510866519305706e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(8,21,'27','17','1',0.0,'{"at_goal":false,"belief_true":-0.3187826549230799,"distance":0.5}',NULL,NULL,NULL,1.79755108665197277069e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(8,22,'11','63','1',0.0,'{"at_goal":false,"belief_true":-0.018697568058886782,"distance":0.5}',NULL,NULL,NULL,1.79755108665201568602e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(8,23,'7','59','2',0.0,'{"at_goal":false,"belief_true":-0.007593235728525105,"distance":0.25}',NULL,NULL,NULL,1.79755108665205860134e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(8,24,'28','54','2',0.0,'{"at_goal":false,"belief_true":-0.0050128669144007265,"distance":0.0}',NULL,NULL,NULL,1.79755108665210199363e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(9,0,'18','18','0',0.0,'{"at_goal":false,"belief_true":-4.545851093460321,"distance":1.0}',NULL,NULL,NULL,1.79755108665238380431e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(9,1,'30','30','0',0.0,'{"at_goal":false,"belief_true":-1.715702704672049,"distance":1.0}',NULL,NULL,NULL,1.79755108665243101126e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(9,2,'47','47','1',0.0,'{"at_goal":false,"belief_true":-0.07905622105692434,"distance":1.0}',NULL,NULL,NULL,1.79755108665247511864e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(9,3,'30','30','2',0.0,'{"at_goal":false,"belief_true":-0.013401625993413768,"distance":0.8}',NULL,NULL,NULL,1.79755108665251803396e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(9,4,'44','44','2',0.0,'{"at_goal":false,"belief_true":-0.02646888852810636,"distance":0.6}',NULL,NULL,NULL,1.79755108665256023402e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(9,5,'2','2','2',0.0,'{"at_goal":false,"belief_true":-0.25227357866927136,"distance":0.4}',NULL,NULL,NULL,1.79755108665260291095e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(9,6,'51','51','1',0.0,'{"at_goal":false,"belief_true":-0.16000076336979907,"distance":0.4}',NULL,NULL,NULL,1.7975510866526458264e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(9,7,'29','29','2',0.0,'{"at_goal":false,"belief_true":-0.022852318512185388,"distance":0.2}',NULL,NULL,NULL,1.79755108665268874173e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(9,8,'56','56','2',10.0,'{"at_goal":true,"belief_true":-0.0025480151711392285,"distance":0.0}',NULL,NULL,NULL,1.79755108665273022651e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(9,9,'51','51','2',10.0,'{"at_goal":true,"belief_true":-0.048834936772139015,"distance":0.0}',NULL,NULL,NULL,1.79755108665277218817e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(9,10,'51','51','3',10.0,'{"at_goal":true,"belief_true":-0.0950034231599648,"distance":0.0}',NULL,NULL,NULL,1.79755108665281414983e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(9,11,'51','51','3',10.0,'{"at_goal":true,"belief_true":-0.14104820282555464,"distance":0.0}',NULL,NULL,NULL,1.79755108665287828442e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(9,12,'51','51','2',10.0,'{"at_goal":true,"belief_true":-0.18696380216565212,"distance":0.0}',NULL,NULL,NULL,1.79755108665292358399e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(9,13,'51','51','3',10.0,'{"at_goal":true,"belief_true":-0.23274454023765512,"distance":0.0}',NULL,NULL,NULL,1797551086.65297,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(9,14,'77','77','3',10.0,'{"at_goal":true,"belief_true":-0.27838452388360135,"distance":0.0}',NULL,NULL,NULL,1.79755108665301203724e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(9,15,'77','77','3',10.0,'{"at_goal":true,"belief_true":-0.32387764417288567,"distance":0.0}',NULL,NULL,NULL,1.79755108665305304523e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(9,16,'25','25','2',10.0,'{"at_goal":true,"belief_true":-0.5319853082126498,"distance":0.0}',NULL,NULL,NULL,1.79755108665309429162e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(9,17,'51','51','3',10.0,'{"at_goal":true,"belief_true":-0.46053098494896094,"distance":0.0}',NULL,NULL,NULL,1.79755108665313649172e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(9,18,'25','25','3',10.0,'{"at_goal":true,"belief_true":-0.6681344262758353,"distance":0.0}',NULL,NULL,NULL,1.79755108665317821507e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(9,19,'51','51','1',0.0,'{"at_goal":false,"belief_true":-0.5576742924933233,"distance":0.0}',NULL,NULL,NULL,1.79755108665322065357e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(9,20,'35','35','0',10.0,'{"at_goal":true,"belief_true":-0.05477132316369948,"distance":0.0}',NULL,NULL,NULL,1.79755108668138217928e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(9,21,'51','51','3',10.0,'{"at_goal":true,"belief_true":-0.08909506087841312,"distance":0.0}',NULL,NULL,NULL,1.79755108668149447444e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(9,22,'51','51','3',10.0,'{"at_goal":true,"belief_true":-0.1351559913579643,"distance":0.0}',NULL,NULL,NULL,1.79755108668154263496e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(9,23,'25','25','3',10.0,'{"at_goal":true,"belief_true":-0.3438561906171671,"distance":0.0}',NULL,NULL,NULL,1.79755108668158793453e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(9,24,'25','25','2',10.0,'{"at_goal":true,"belief_true":-0.5434316600418083,"distance":0.0}',NULL,NULL,NULL,1.79755108668163180352e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(10,0,'43','43','2',0.0,'{"at_goal":false,"belief_true":-2.0794416033609044,"distance":1.25}',NULL,NULL,NULL,1.79755108668209910389e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(10,1,'70','70','0',0.0,'{"at_goal":false,"belief_true":-0.05715844544152748,"distance":1.25}',NULL,NULL,NULL,1.79755108668214845651e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(10,2,'64','64','2',0.0,'{"at_goal":false,"belief_true":-0.007889012644732851,"distance":1.0}',NULL,NULL,NULL,1.79755108668219423296e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(10,3,'44','44','2',0.0,'{"at_goal":false,"belief_true":-0.02632563675462296,"distance":0.75}',NULL,NULL,NULL,1.79755108668223786356e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(10,4,'28','28','2',0.0,'{"at_goal":false,"belief_true":-0.012719351252149735,"distance":0.5}',NULL,NULL,NULL,1.79755108668228340143e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(10,5,'51','51','0',0.0,'{"at_goal":false,"belief_true":-0.04930448721838476,"distance":0.5}',NULL,NULL,NULL,1.79755108668233942988e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(10,6,'53','53','2',0.0,'{"at_goal":false,"belief_true":-0.005225267335373207,"distance":0.25}',NULL,NULL,NULL,1.79755108668238329887e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(10,7,'38','38','2',0.0,'{"at_goal":false,"belief_true":-0.0124560885148437,"distance":0.0}',NULL,NULL,NULL,1.79755108668242692942e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(10,8,'77','77','0',10.0,'{"at_goal":true,"belief_true":-0.049241867270345185,"distance":0.0}',NULL,NULL,NULL,1.79755108668246984483e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(10,9,'5','5','3',10.0,'{"at_goal":true,"belief_true":-0.25643190471946653,"distance":0.0}',NULL,NULL,NULL,1.79755108668251562115e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(10,10,'31','31','3',10.0,'{"at_goal":true,"belief_true":-0.02297008414841728,"distance":0.0}',NULL,NULL,NULL,1.79755108668255972857e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(10,11,'5','5','3',10.0,'{"at_goal":true,"belief_true":-0.23083471684232215,"distance":0.0}',NULL,NULL,NULL,1.79755108668260264398e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(10,12,'5','5','3',10.0,'{"at_goal":true,"belief_true":-0.4299615527260974,"distance":0.0}',NULL,NULL,NULL,1.79755108668264627458e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(10,13,'5','5','3',10.0,'{"at_goal":true,"belief_true":-0.6223184291866977,"distance":0.0}',NULL,NULL,NULL,1.79755108668269038196e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(10,14,'31','31','3',10.0,'{"at_goal":true,"belief_true":-0.06674425785896165,"distance":0.0}',NULL,NULL,NULL,1.79755108668273353572e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(10,15,'5','5','3',10.0,'{"at_goal":true,"belief_true":-0.27286655308441077,"distance":0.0}',NULL,NULL,NULL,1.79755108668277907373e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(10,16,'31','31','3',10.0,'{"at_goal":true,"belief_true":-0.07370181256322073,"distance":0.0}',NULL,NULL,NULL,1.79755108668282270432e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(10,17,'5','5','3',10.0,'{"at_goal":true,"belief_true":-0.2802145933726594,"distance":0.0}',NULL,NULL,NULL,1.79755108668288493154e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(10,18,'57','57','3',10.0,'{"at_goal":true,"belief_true":-0.06102591845035299,"distance":0.0}',NULL,NULL,NULL,1.7975510866829285621e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(10,19,'31','31','3',10.0,'{"at_goal":true,"belief_true":-0.07104570402258292,"distance":0.0}',NULL,NULL,NULL,1.79755108668297195438e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(10,20,'57','57','3',10.0,'{"at_goal":true,"belief_true":-0.07067449695743888,"distance":0.0}',NULL,NULL,NULL,1.79755108668301439287e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(10,21,'5','5','3',10.0,'{"at_goal":true,"belief_true":-0.27955290642201813,"distance":0.0}',NULL,NULL,NULL,1.79755108668305683137e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(10,22,'5','5','3',10.0,'{"at_goal":true,"belief_true":-0.4793472138929822,"distance":0.0}',NULL,NULL,NULL,1.79755108668309879303e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(10,23,'57','57','3',10.0,'{"at_goal":true,"belief_true":-0.08839742048482346,"distance":0.0}',NULL,NULL,NULL,1.79755108668314051625e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(10,24,'57','57','3',10.0,'{"at_goal":true,"belief_true":-0.09314210073972262,"distance":0.0}',NULL,NULL,NULL,1.79755108668318676953e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(11,0,'14','66','0',0.0,'{"at_goal":false,"belief_true":-1.0986124209391486,"distance":1.0}',NULL,NULL,NULL,1.79755108821816062926e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(11,1,'70','70','2',0.0,'{"at_goal":false,"belief_true":-0.022086809627955173,"distance":0.0}',NULL,NULL,NULL,1.79755108821822524077e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(11,2,'17','69','0',10.0,'{"at_goal":true,"belief_true":-0.007618851281677053,"distance":0.0}',NULL,NULL,NULL,1.79755108821827244754e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(11,3,'75','75','3',10.0,'{"at_goal":true,"belief_true":-0.005012994362100454,"distance":0.0}',NULL,NULL,NULL,1.79755108821831774716e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(11,4,'49','75','3',10.0,'{"at_goal":true,"belief_true":-0.009975596439900425,"distance":0.0}',NULL,NULL,NULL,1.79755108821836304664e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(11,5,'23','75','3',10.0,'{"at_goal":true,"belief_true":-0.014925730104411228,"distance":0.0}',NULL,NULL,NULL,1.79755108821840739246e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(11,6,'23','75','3',10.0,'{"at_goal":true,"belief_true":-0.01986336501610486,"distance":0.0}',NULL,NULL,NULL,1.79755108821845102314e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(11,7,'23','75','3',10.0,'{"at_goal":true,"belief_true":-0.02478847110135618,"distance":0.0}',NULL,NULL,NULL,1.79755108821849465374e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(11,8,'75','75','3',10.0,'{"at_goal":true,"belief_true":-0.029701018528872858,"distance":0.0}',NULL,NULL,NULL,1.79755108821854686735e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(11,9,'75','75','3',10.0,'{"at_goal":true,"belief_true":-0.03460097771251869,"distance":0.0}',NULL,NULL,NULL,1.79755108821860551835e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(11,10,'23','75','3',10.0,'{"at_goal":true,"belief_true":-0.03948831931412644,"distance":0.0}',NULL,NULL,NULL,1.79755108821864938734e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(11,11,'49','75','3',10.0,'{"at_goal":true,"belief_true":-0.044363014246296295,"distance":0.0}',NULL,NULL,NULL,1.79755108821869277954e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(11,12,'23','75','3',10.0,'{"at_goal":true,"belief_true":-0.04922503367518116,"distance":0.0}',NULL,NULL,NULL,1.79755108821873617165e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(11,13,'49','75','3',10.0,'{"at_goal":true,"belief_true":-0.05407434902325847,"distance":0.0}',NULL,NULL,NULL,1.7975510882187793255e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(11,14,'75','75','3',10.0,'{"at_goal":true,"belief_true":-0.05891093197208486,"distance":0.0}',NULL,NULL,NULL,1.79755108821883797642e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(11,15,'23','75','2',0.0,'{"at_goal":false,"belief_true":-0.06373475446503818,"distance":1.0}',NULL,NULL,NULL,1.79755108821888208393e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(11,16,'25','51','1',0.0,'{"at_goal":false,"belief_true":-0.049258077823792545,"distance":1.0}',NULL,NULL,NULL,1.79755108821892809868e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(11,17,'74','74','1',0.0,'{"at_goal":false,"belief_true":-0.005225025720561938,"distance":1.0}',NULL,NULL,NULL,1.7975510882189712524e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(11,18,'44','70','2',0.0,'{"at_goal":false,"belief_true":-0.007492254338725468,"distance":0.0}',NULL,NULL,NULL,1.79755108821902680402e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(11,19,'40','65','1',0.0,'{"at_goal":false,"belief_true":-0.007509154624687708,"distance":0.0}',NULL,NULL,NULL,1.797551088219073534e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(11,20,'19','71','1',10.0,'{"at_goal":true,"belief_true":-0.005012447236781847,"distance":0.0}',NULL,NULL,NULL,1.79755108821911740307e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(11,21,'49','75','3',10.0,'{"at_goal":true,"belief_true":-0.00500001065593958,"distance":0.0}',NULL,NULL,NULL,1.7975510882191603184e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(11,22,'49','75','3',10.0,'{"at_goal":true,"belief_true":-0.009962645283194682,"distance":0.0}',NULL,NULL,NULL,1.79755108821920537949e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(11,23,'75','75','3',10.0,'{"at_goal":true,"belief_true":-0.014912811567623807,"distance":0.0}',NULL,NULL,NULL,1.79755108821924805637e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(11,24,'23','75','3',10.0,'{"at_goal":true,"belief_true":-0.019850479178133762,"distance":0.0}',NULL,NULL,NULL,1.79755108821929121022e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(12,0,'55','55','2',0.0,'{"at_goal":false,"belief_true":-1.0986124209391486,"distance":0.6666666666666666}',NULL,NULL,NULL,1.7975510882196345329e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(12,1,'56','56','1',0.0,'{"at_goal":false,"belief_true":-0.007416613678696393,"distance":0.6666666666666666}',NULL,NULL,NULL,1.79755108821968460084e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(12,2,'8','60','2',0.0,'{"at_goal":false,"belief_true":-0.007508590901482481,"distance":0.3333333333333333}',NULL,NULL,NULL,1797551088.21973,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(12,3,'34','65','2',10.0,'{"at_goal":true,"belief_true":-0.007509276558390399,"distance":0.0}',NULL,NULL,NULL,1.79755108821977448467e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(12,4,'18','70','3',10.0,'{"at_goal":true,"belief_true":-0.007509281020647407,"distance":0.0}',NULL,NULL,NULL,1.79755108821983528143e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(12,5,'44','70','3',10.0,'{"at_goal":true,"belief_true":-0.014943934958987715,"distance":0.0}',NULL,NULL,NULL,1.79755108821987986565e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(12,6,'44','70','3',10.0,'{"at_goal":true,"belief_true":-0.02235983980670886,"distance":0.0}',NULL,NULL,NULL,1.7975510882199234962e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(12,7,'70','70','3',10.0,'{"at_goal":true,"belief_true":-0.029756903791676947,"distance":0.0}',NULL,NULL,NULL,1.79755108821996712679e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(12,8,'44','70','3',10.0,'{"at_goal":true,"belief_true":-0.037135035432058316,"distance":0.0}',NULL,NULL,NULL,1797551088.22001,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(12,9,'44','70','3',10.0,'{"at_goal":true,"belief_true":-0.04449414352216152,"distance":0.0}',NULL,NULL,NULL,1.7975510882200522423e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(12,10,'44','70','3',10.0,'{"at_goal":true,"belief_true":-0.05183413714417595,"distance":0.0}',NULL,NULL,NULL,1.79755108822009444236e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(12,11,'18','70','3',10.0,'{"at_goal":true,"belief_true":-0.059154925679977044,"distance":0.0}',NULL,NULL,NULL,1.79755108822014212613e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(12,12,'44','70','3',10.0,'{"at_goal":true,"belief_true":-0.06645641882298614,"distance":0.0}',NULL,NULL,NULL,1.79755108822018504145e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(12,13,'18','70','3',10.0,'{"at_goal":true,"belief_true":-0.07373852659009117,"distance":0.0}',NULL,NULL,NULL,1.79755108822022795678e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(12,14,'18','70','3',10.0,'{"at_goal":true,"belief_true":-0.08100115933362217,"distance":0.0}',NULL,NULL,NULL,1.79755108822027063371e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(12,15,'70','70','3',10.0,'{"at_goal":true,"belief_true":-0.0882442277533746,"distance":0.0}',NULL,NULL,NULL,1.79755108822031331059e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(12,16,'44','70','3',10.0,'{"at_goal":true,"belief_true":-0.09546764290868803,"distance":0.0}',NULL,NULL,NULL,1.79755108822035694115e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(12,17,'18','70','3',10.0,'{"at_goal":true,"belief_true":-0.10267131623056569,"distance":0.0}',NULL,NULL,NULL,1.79755108822039961821e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(12,18,'18','70','3',10.0,'{"at_goal":true,"belief_true":-0.1098551595338415,"distance":0.0}',NULL,NULL,NULL,1.79755108822044420242e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(12,19,'44','70','3',10.0,'{"at_goal":true,"belief_true":-0.11701908502938596,"distance":0.0}',NULL,NULL,NULL,1.79755108822048711774e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(12,20,'18','70','3',10.0,'{"at_goal":true,"belief_true":-0.12416300533635072,"distance":0.0}',NULL,NULL,NULL,1.79755108822053217892e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(12,21,'44','70','3',10.0,'{"at_goal":true,"belief_true":-0.13128683349444747,"distance":0.0}',NULL,NULL,NULL,1.79755108822057628635e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(12,22,'70','70','1',0.0,'{"at_goal":false,"belief_true":-0.1383904829762601,"distance":0.0}',NULL,NULL,NULL,1797551088.22062,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(12,23,'64','64','0',10.0,'{"at_goal":true,"belief_true":-0.008551851324211324,"distance":0.0}',NULL,NULL,NULL,1.79755108822066330905e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(12,24,'70','70','3',10.0,'{"at_goal":true,"belief_true":-0.00751706571928068,"distance":0.0}',NULL,NULL,NULL,1.79755108822070598607e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(13,0,'51','77','1',0.0,'{"at_goal":false,"belief_true":-2.995732284826562,"distance":1.0}',NULL,NULL,NULL,1.79755108822101473814e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(13,1,'14','66','0',0.0,'{"at_goal":false,"belief_true":-0.09097186888120756,"distance":1.0}',NULL,NULL,NULL,1.79755108822106504443e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(13,2,'25','77','1',0.0,'{"at_goal":false,"belief_true":-0.05058078427446877,"distance":1.0}',NULL,NULL,NULL,1.79755108822111058235e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(13,3,'40','66','2',0.0,'{"at_goal":false,"belief_true":-0.005231905974718787,"distance":0.75}',NULL,NULL,NULL,1.7975510882211556434e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(13,4,'19','71','2',0.0,'{"at_goal":false,"belief_true":-0.005001102585857842,"distance":0.5}',NULL,NULL,NULL,1.79755108822120022778e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(13,5,'76','76','2',0.0,'{"at_goal":false,"belief_true":-0.00250310272154608,"distance":0.25}',NULL,NULL,NULL,1.79755108828536438935e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(13,6,'25','77','1',0.0,'{"at_goal":false,"belief_true":-0.04879013667404375,"distance":0.25}',NULL,NULL,NULL,1.79755108828557515145e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(13,7,'49','75','2',0.0,'{"at_goal":false,"belief_true":-0.005222594040999118,"distance":0.0}',NULL,NULL,NULL,1.79755108828562569622e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(13,8,'74','74','1',10.0,'{"at_goal":true,"belief_true":-0.005001056252813996,"distance":0.0}',NULL,NULL,NULL,1.79755108828567266459e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(13,9,'44','70','3',10.0,'{"at_goal":true,"belief_true":-0.007490586939200794,"distance":0.0}',NULL,NULL,NULL,1.79755108828571724894e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(13,10,'44','70','3',10.0,'{"at_goal":true,"belief_true":-0.014925287854896219,"distance":0.0}',NULL,NULL,NULL,1.79755108828576588633e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(13,11,'70','70','3',10.0,'{"at_goal":true,"belief_true":-0.022341239902046617,"distance":0.0}',NULL,NULL,NULL,1.79755108828582835199e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(13,12,'18','70','2',0.0,'{"at_goal":false,"belief_true":-0.029738351316518585,"distance":0.25}',NULL,NULL,NULL,1.79755108828587293625e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(13,13,'13','65','1',0.0,'{"at_goal":false,"belief_true":-0.0076769970420729194,"distance":0.25}',NULL,NULL,NULL,1.79755108828591966636e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(13,14,'71','71','1',0.0,'{"at_goal":false,"belief_true":-0.0050132843951944395,"distance":0.25}',NULL,NULL,NULL,1.79755108828596735e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(13,15,'49','75','2',0.0,'{"at_goal":false,"belief_true":-0.005000014820835341,"distance":0.0}',NULL,NULL,NULL,1.79755108828601145739e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(13,16,'51','77','1',0.0,'{"at_goal":false,"belief_true":-0.046519448470908165,"distance":0.0}',NULL,NULL,NULL,1.79755108828605389597e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(13,17,'48','74','1',10.0,'{"at_goal":true,"belief_true":-0.005210810276524036,"distance":0.0}',NULL,NULL,NULL,1.79755108828609585763e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(13,18,'44','70','3',10.0,'{"at_goal":true,"belief_true":-0.0074921484972063634,"distance":0.0}',NULL,NULL,NULL,1.79755108828613781929e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(13,19,'18','70','3',10.0,'{"at_goal":true,"belief_true":-0.014926845488812734,"distance":0.0}',NULL,NULL,NULL,1.79755108828618431087e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(13,20,'18','70','3',10.0,'{"at_goal":true,"belief_true":-0.022342793593323806,"distance":0.0}',NULL,NULL,NULL,1.79755108828622627253e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(13,21,'70','70','3',10.0,'{"at_goal":true,"belief_true":-0.029739901045937822,"distance":0.0}',NULL,NULL,NULL,1.7975510882862679958e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(13,22,'44','70','3',10.0,'{"at_goal":true,"belief_true":-0.037118076364199615,"distance":0.0}',NULL,NULL,NULL,1.79755108828631043438e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(13,23,'70','70','3',10.0,'{"at_goal":true,"belief_true":-0.044477228341767816,"distance":0.0}',NULL,NULL,NULL,1.7975510882863533497e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(13,24,'70','70','3',10.0,'{"at_goal":true,"belief_true":-0.05181726606015702,"distance":0.0}',NULL,NULL,NULL,1.79755108828639817235e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(14,0,'58','58','0',0.0,'{"at_goal":false,"belief_true":-1.3862944898455956,"distance":1.0}',NULL,NULL,NULL,1.79755108828687739375e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(14,1,'2','54','1',0.0,'{"at_goal":false,"belief_true":-0.019608500045533273,"distance":1.0}',NULL,NULL,NULL,1.79755108828693032263e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(14,2,'6','58','2',0.0,'{"at_goal":false,"belief_true":-0.00760012413957134,"distance":0.8}',NULL,NULL,NULL,1.79755108828698039052e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(14,3,'11','63','2',0.0,'{"at_goal":false,"belief_true":-0.007509959002358624,"distance":0.6}',NULL,NULL,NULL,1.79755108828702378272e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(14,4,'68','68','2',0.0,'{"at_goal":false,"belief_true":-0.007509286421145456,"distance":0.4}',NULL,NULL,NULL,1.79755108828706812863e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(14,5,'73','73','2',0.0,'{"at_goal":false,"belief_true":-0.005012448195696795,"distance":0.2}',NULL,NULL,NULL,1.79755108828711128235e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(14,6,'77','77','1',0.0,'{"at_goal":false,"belief_true":-0.04652001232377412,"distance":0.2}',NULL,NULL,NULL,1.79755108828715395928e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(14,7,'46','72','2',0.0,'{"at_goal":false,"belief_true":-0.0026088010978122522,"distance":0.0}',NULL,NULL,NULL,1.797551088287197113e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(14,8,'25','51','1',10.0,'{"at_goal":true,"belief_true":-0.048895570880557404,"distance":0.0}',NULL,NULL,NULL,1.79755108828724241261e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(14,9,'67','67','3',10.0,'{"at_goal":true,"belief_true":-0.005223142221500998,"distance":0.0}',NULL,NULL,NULL,1.79755108828728437427e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(14,10,'15','67','3',10.0,'{"at_goal":true,"belief_true":-0.010185217335644703,"distance":0.0}',NULL,NULL,NULL,1.7975510882873284817e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(14,11,'41','67','3',10.0,'{"at_goal":true,"belief_true":-0.01513482297426516,"distance":0.0}',NULL,NULL,NULL,1.79755108828737211225e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(14,12,'28','67','3',10.0,'{"at_goal":true,"belief_true":-0.02007192858321405,"distance":0.0}',NULL,NULL,NULL,1.79755108828741455074e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(14,13,'28','67','3',10.0,'{"at_goal":true,"belief_true":-0.024996504099059402,"distance":0.0}',NULL,NULL,NULL,1.79755108828745698923e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(14,14,'41','67','3',10.0,'{"at_goal":true,"belief_true":-0.029908519700819758,"distance":0.0}',NULL,NULL,NULL,1.79755108828750014308e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(14,15,'15','67','3',10.0,'{"at_goal":true,"belief_true":-0.03480794581279034,"distance":0.0}',NULL,NULL,NULL,1.79755108828754234318e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(14,16,'41','67','3',10.0,'{"at_goal":true,"belief_true":-0.039694753107353486,"distance":0.0}',NULL,NULL,NULL,1.79755108828758502007e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(14,17,'28','67','3',10.0,'{"at_goal":true,"belief_true":-0.0445689125077775,"distance":0.0}',NULL,NULL,NULL,1.79755108828763842578e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(14,18,'28','67','2',0.0,'{"at_goal":false,"belief_true":-0.04943039519100023,"distance":0.2}',NULL,NULL,NULL,1.79755108828768301017e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(14,19,'62','62','0',0.0,'{"at_goal":false,"belief_true":-0.005225921851780724,"distance":0.2}',NULL,NULL,NULL,1.79755108828772616389e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(14,20,'25','51','0',0.0,'{"at_goal":false,"belief_true":-0.04652969214628322,"distance":0.2}',NULL,NULL,NULL,1.79755108828776907921e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(14,21,'72','72','2',0.0,'{"at_goal":false,"belief_true":-0.0026088262519028405,"distance":0.0}',NULL,NULL,NULL,1.79755108828782653816e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(14,22,'51','51','0',0.0,'{"at_goal":false,"belief_true":-0.04889559597173343,"distance":0.0}',NULL,NULL,NULL,1.79755108828787207603e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(14,23,'26','73','0',10.0,'{"at_goal":true,"belief_true":-0.0052231423518720455,"distance":0.0}',NULL,NULL,NULL,1.79755108828791427613e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
INSERT INTO "steps" VALUES(14,24,'67','67','3',10.0,'{"at_goal":true,"belief_true":-0.00500105930240724,"distance":0.0}',NULL,NULL,NULL,1.79755108828795623779e+09,NULL,NULL,NULL,NULL,NULL,NULL,NULL);
CREATE TABLE studies (
    id INTEGER PRIMARY KEY,
    name TEXT NOT NULL UNIQUE,
    domain TEXT NOT NULL,
    seed INTEGER NOT NULL,
    protocol_yaml TEXT NOT NULL,
    created REAL NOT NULL
);
INSERT INTO "studies" VALUES(1,'gridnav-small','gridnav',7,'# A small gridnav protocol for tests: the shipped study''s shape with fewer episodes.
name: gridnav-small
domain: gridnav
seed: 7
options:
  dyn_smoothing: 0.1
  end_at_goal: false    # every episode runs its 25 steps: the tests count steps and key presses
simulated_user:
  name: bayes
  options: {theta: 0.0}
instructions: Reach the green goal pose.
blocks:
  - name: practice
    practice: true
    conditions: [unassisted]
    episodes: 1
  - name: baseline
    conditions: [unassisted, naive_ase]
    ordering: counterbalanced
    episodes: 4
    questionnaire:
      items: [I was often able to infer my current position and orientation, I often found the guidance helpful]
  - name: assisted
    conditions: [ase]
    episodes: 2
    retrain:
      data_blocks: [baseline]
      pool: study
    questionnaire:
      items: [I often found the guidance helpful]
',1.79755108350646162032e+09);
CREATE TABLE study_runs (
    id INTEGER PRIMARY KEY,
    study_id INTEGER NOT NULL REFERENCES studies(id),
    started REAL NOT NULL,
    provenance TEXT NOT NULL
);
INSERT INTO "study_runs" VALUES(1,1,1.79755108403352975845e+09,'{"ase_study": "0.1.0", "command": "ase-study simulate-study", "domain": "gridnav", "domain_distribution": "ase-study", "domain_version": "0.1.0", "git_commit": "a7b3de44bedd00689e1cb97361151a67bedaa46c", "git_dirty": false, "gymnasium": "1.4.0", "numpy": "2.4.6", "platform": "Linux-6.18.44-fc-v2836-x86_64-with-glibc2.36", "python": "3.11.7", "torch": "2.13.0+cpu", "viser": "1.1.1"}');
COMMIT;
PRAGMA user_version = 5;
